"""The live pipeline: raw IMU samples, skeleton or depth frames pushed in, fused track out; causal, bounded memory."""

if __name__ != "limbtrack.tracking":  # the folder imported as a top-level package, e.g. from the repo root
    raise ImportError("this folder is the package limbtrack.tracking: import it as 'limbtrack.tracking' "
                      f"(after 'pip install -e .'), not as '{__name__}'")
