"""Thread control for the C++ pair loops."""

from ._core import get_num_threads, set_num_threads


class NumThreads:
    """Context manager that sets the number of threads and restores the previous value.

    Example::

        with vdwdrop.NumThreads(1):
            integ.run(100)
    """

    def __init__(self, n: int):
        self.n = int(n)
        self._previous = None

    def __enter__(self):
        self._previous = get_num_threads()
        set_num_threads(self.n)
        return self

    def __exit__(self, *exc):
        set_num_threads(self._previous)
        return False
