"""The device library: one module per family, each declaring its parameters (units,
bounds, help), its SRM column (``coefficients``), its links and its law in the kernel.

* :mod:`.rigid` — shaft, gear, differential (constraints only)
* :mod:`.lossy` — gear and planetary set with mesh efficiency and bearing friction (MSL
  LossyGear)
* :mod:`.friction` — clutch, brake, one-way clutch, bearing friction (laws, heat and
  guards of (20)–(22))
* :mod:`.elastic` — spring-damper (18), elastic backlash (contact events), damper
* :mod:`.converter` — torque converter
* :mod:`.eddy` — eddy current brake (MSL EddyCurrentTorque), with the disc's temperature
* :mod:`.loads` — external moments

Adding a kind: a model here with ``kind``, ``GROUP``, ``LINKS`` (and ``coefficients`` if it
has an SRM column), its law in the kernel's moment sum, its tests and its editor symbol.
"""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import Field

from vsdyn.devices.converter import TorqueConverter
from vsdyn.devices.eddy import EddyCurrentBrake
from vsdyn.devices.elastic import Damper, ElastoBacklash, SpringDamper
from vsdyn.devices.friction import (
    BearingFriction,
    Brake,
    Clutch,
    OneWayClutch,
    RoadLoad,
    WheelContact,
)
from vsdyn.devices.loads import SpeedCurveLoad, TorqueLoad
from vsdyn.devices.lossy import GearLoss, LossyDifferential, LossyGear, expand
from vsdyn.devices.rigid import Differential, Gear, Shaft

DEVICE_TYPES: tuple[Any, ...] = (
    Shaft,
    Gear,
    Differential,
    LossyGear,
    LossyDifferential,
    Clutch,
    Brake,
    OneWayClutch,
    BearingFriction,
    RoadLoad,
    WheelContact,
    SpringDamper,
    ElastoBacklash,
    Damper,
    TorqueConverter,
    EddyCurrentBrake,
)
LOAD_TYPES: tuple[Any, ...] = (TorqueLoad, SpeedCurveLoad)


def _kind(t: Any) -> str:
    return str(t.model_fields["kind"].annotation.__args__[0])


KINDS: dict[str, Any] = {_kind(t): t for t in DEVICE_TYPES}
LOAD_KINDS: dict[str, Any] = {_kind(t): t for t in LOAD_TYPES}
LINK_COUNT = {k: len(t.LINKS) for k, t in KINDS.items()}
# a lossy gear's loss element is an SRM column of its own, not a scheme device
GROUP_OF = {k: t.GROUP for k, t in KINDS.items()} | {"gear_loss": GearLoss.GROUP}
RIGID_KINDS = tuple(k for k, t in KINDS.items() if t.GROUP == "rigid")
FRICTION_KINDS = tuple(k for k, t in KINDS.items() if t.GROUP == "friction")
ELASTIC_KINDS = tuple(k for k, t in KINDS.items() if t.GROUP == "elastic")

Device = Annotated[
    Shaft
    | Gear
    | Differential
    | LossyGear
    | LossyDifferential
    | Clutch
    | Brake
    | OneWayClutch
    | BearingFriction
    | RoadLoad
    | WheelContact
    | SpringDamper
    | ElastoBacklash
    | Damper
    | TorqueConverter
    | EddyCurrentBrake,
    Field(discriminator="kind"),
]
Load = Annotated[TorqueLoad | SpeedCurveLoad, Field(discriminator="kind")]

__all__ = [
    "ELASTIC_KINDS",
    "FRICTION_KINDS",
    "GROUP_OF",
    "KINDS",
    "LINK_COUNT",
    "LOAD_KINDS",
    "RIGID_KINDS",
    "BearingFriction",
    "Brake",
    "Clutch",
    "Damper",
    "Device",
    "Differential",
    "EddyCurrentBrake",
    "ElastoBacklash",
    "Gear",
    "GearLoss",
    "LossyDifferential",
    "LossyGear",
    "Load",
    "OneWayClutch",
    "RoadLoad",
    "WheelContact",
    "Shaft",
    "SpeedCurveLoad",
    "SpringDamper",
    "TorqueConverter",
    "TorqueLoad",
    "expand",
]
