"""Test order: the modules with a test marked ``slow`` first, so that pytest-xdist
(``-n 2 --dist loadscope``, pyproject.toml) starts the longest ones while the other worker
runs the rest, instead of ending on one of them alone."""


def pytest_collection_modifyitems(items):
    slow = {item.module.__name__ for item in items if item.get_closest_marker("slow")}
    items.sort(key=lambda item: item.module.__name__ not in slow)  # stable: module order kept
