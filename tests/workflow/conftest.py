"""Registers the ``workflow`` marker of the end-to-end tests (tests/workflow/test_workflow.py)."""


def pytest_configure(config):
    config.addinivalue_line(
        "markers", "workflow: runs the smoke preset of the workflow end to end (about a minute; -m 'not workflow')"
    )
