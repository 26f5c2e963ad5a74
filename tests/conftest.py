"""Fixtures shared by every test."""

import pytest


@pytest.fixture(autouse=True)
def restore_thread_setting():
    """Give each test the process's thread setting back as it found it."""
    try:
        import hoomd_confsusp

        before = hoomd_confsusp.get_num_threads()
    except (ImportError, AttributeError):  # no compiled module: nothing to restore
        yield
        return
    yield
    hoomd_confsusp.set_num_threads(before)
