# The limbtrack documentation site: `mkdocs build --strict` (warnings are errors), then open site/index.html.
# Pages: docs/*.md, the method notes (docs/methods/), the executed notebooks (docs/notebooks links to
# notebooks/, rendered with their stored outputs, never re-run here) and an API reference generated from
# the package list (docs/hooks/api_pages.py). The navigation follows the folder tree.
site_name: limbtrack
site_description: Upper-limb trajectory tracking by fusing a wrist-worn IMU with Kinect joints
docs_dir: docs
site_dir: site
use_directory_urls: false  # the built site opens from the file system, without a server
theme:
  name: mkdocs
exclude_docs: |
  hooks/
hooks:
  - docs/hooks/api_pages.py
  - docs/hooks/notebook_links.py
plugins:
  - search
  - mkdocs-jupyter:
      execute: false
      include_source: true
      cache: false  # nothing written into the working tree (its default is .cache/ there)
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          options:
            docstring_style: numpy
            docstring_options:
              warn_unknown_params: false
              warn_missing_types: false
            show_source: false
            separate_signature: true  # signatures and values in code blocks, headings stay short
            line_length: 100
            show_signature_annotations: true
            show_root_heading: false
            show_submodules: false
            members_order: source
            heading_level: 2
markdown_extensions:
  - admonition
  - toc:
      permalink: true
validation:
  links:
    not_found: warn
    anchors: warn
    unrecognized_links: warn
