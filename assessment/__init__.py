"""Clinical kinematic metrics of a wrist track (movements, SPARC, LDLJ, velocity peaks, joint angles): pure functions on arrays."""

if __name__ != "limbtrack.assessment":  # the folder imported as a top-level package, e.g. from the repo root
    raise ImportError("this folder is the package limbtrack.assessment: import it as 'limbtrack.assessment' "
                      f"(after 'pip install -e .'), not as '{__name__}'")
