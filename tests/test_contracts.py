"""The declared contracts (curvedfold.contracts) are what the model, motion and report
classes offer: every member a protocol names exists on each class that claims it, with
the keyword arguments the exporters and the CLI pass."""

import inspect

import pytest

from curvedfold import contracts
from curvedfold.developability import DevelopabilityReport
from curvedfold.mesh import Mesh
from curvedfold.model import FoldModel
from curvedfold.motion import FoldMotion
from curvedfold.multicrease import Sheet, SheetMotion, SheetReport
from curvedfold.rotational import RotationalFrame, RotationalMotion, RotationalReport


def members(protocol) -> list[str]:
    own = [k for k in vars(protocol) if not k.startswith("_")]
    return own + list(vars(protocol).get("__annotations__", {}))


def has(cls, name: str) -> bool:
    if name in getattr(cls, "__dataclass_fields__", {}):
        return True
    try:
        inspect.getattr_static(cls, name)
    except AttributeError:
        return False
    return True


CASES = [(contracts.Model, c) for c in (FoldModel, Sheet, RotationalFrame)]
CASES += [(contracts.Motion, c) for c in (FoldMotion, SheetMotion, RotationalMotion)]
CASES += [(contracts.Report, c) for c in (DevelopabilityReport, SheetReport, RotationalReport)]


@pytest.mark.parametrize("protocol,cls", CASES, ids=lambda x: x.__name__)
def test_classes_keep_their_contract(protocol, cls):
    names = members(protocol)
    assert len(names) >= 4
    missing = [n for n in names if not has(cls, n)]
    assert not missing, f"{cls.__name__} lacks {missing} of {protocol.__name__}"


@pytest.mark.parametrize("cls", [FoldModel, Sheet, RotationalFrame])
def test_report_takes_tolerance_and_collisions(cls):
    params = inspect.signature(cls.report).parameters
    assert {"tolerance", "collisions"} <= set(params)


def test_a_class_without_the_members_is_told_apart():
    assert not has(Mesh, "report") and not has(FoldModel, "meshes")
    assert contracts.MOTIONS == (FoldMotion, RotationalMotion) and issubclass(SheetMotion, FoldMotion)
