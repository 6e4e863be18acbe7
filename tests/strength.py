"""How many examples a property test draws. `python -m pytest` (CI's run) draws a
tenth of each test's full count (at least 10, never more than the full count);
`python -m pytest --slow` draws the full count. conftest.py sets FULL from --slow
before any test module is imported, so `@settings(max_examples=examples(N))` reads it
at collection."""
FULL = False


def examples(n):
    """The examples a test whose full-strength count is `n` draws in this run."""
    return n if FULL else min(n, max(10, n // 10))
