"""The seeded faults of ``make mutants`` still apply: each edit finds its text exactly
once in the tree (a refactor that moves a term must move its fault with it)."""

import pytest

from tests.mutants import FAULTS, PHYSICS_TESTS, ROOT


@pytest.mark.parametrize("fault", FAULTS, ids=[fault.name for fault in FAULTS])
def test_each_seeded_fault_applies_once(fault):
    for edit in fault.edits:
        assert (ROOT / edit.path).read_text().count(edit.find) == 1, (edit.path, edit.find)
        assert edit.replace != edit.find and ("1e-4" in edit.replace or fault.rule)


def test_the_physics_tests_exist():
    assert all((ROOT / name).is_file() for name in PHYSICS_TESTS)
