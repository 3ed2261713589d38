"""Test order for pytest-xdist (``-n 2 --dist worksteal``, pyproject.toml): the tests
marked ``slow`` are split between the two halves of the run, each half starting with
its share, so that each worker begins with the long ones (worksteal hands each worker a
contiguous half and lets an idle one take from the other's end) instead of one worker
ending the run on all of them alone."""


def pytest_collection_modifyitems(items):
    slow = [item for item in items if item.get_closest_marker("slow")]
    fast = [item for item in items if not item.get_closest_marker("slow")]
    first, second = slow[::2], slow[1::2]
    cut = max(len(items) // 2 - len(first), 0)
    items[:] = first + fast[:cut] + second + fast[cut:]
