"""Runs pytest on one test file for ctest: exit status 77 (skipped) when pytest or the awquad
module cannot be imported, pytest's status otherwise (5, nothing collected, counts as failed)."""
import sys


def main():
    try:
        import pytest
    except ImportError:
        print("skipped: pytest is not installed (Debian: python3-pytest)")
        return 77
    try:
        import awquad  # noqa: F401
    except ImportError as e:
        print(f"skipped: the awquad module cannot be imported ({e}); is PYTHONPATH the build's python/?")
        return 77
    return pytest.main(["-q", "-p", "no:cacheprovider", "--rootdir", sys.argv[1].rsplit("/", 1)[0],
                        *sys.argv[1:]])


# Guarded: Dask's worker processes (multiprocessing spawn) import __main__ again, and an
# unguarded pytest.main here would start the tests, and a cluster, in every worker.
if __name__ == "__main__":
    sys.exit(main())
