"""The action area (Eq. 2): r_a = D_f + 0.167 · V_relative, the range at which a TS calls for COLREGs action.

The paper gives neither D_f nor units (docs/model.md, "Action area (Eq. 2)"). Read with V_relative in m/s and r_a in nm,
and D_f = 1 nm, Eq. 2 reproduces the paper's head-on entry (2.86 nm at 355 s against 2.94 nm at 345 s) and puts the
stand-on entry at 656 s, where the paper's OS first acts (655 s); the knots reading (0.167 h = 10 min of closing) would
enter the head-on action area at 3.6 nm, 229 s, however small D_f. docs/model.md compares all four Table 3 encounters
(test_sensing_action_area.py computes them). D_f bounds the domain from outside: r_a ≥ D_f > the largest domain radius.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from marine_marl.units import KN


class ActionAreaConfig(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    d_f_nm: float = Field(1.0, gt=0.0, description="D_f, the dangerous forward distance, nm.")
    coefficient: float = Field(0.167, ge=0.0, description="Eq. 2's factor on V_relative: nm per speed unit.")
    speed_unit: Literal["m/s", "kn"] = Field("m/s", description="Unit of V_relative in Eq. 2.")

    @property
    def nm_per_kn(self) -> float:
        """Growth of r_a (nm) per knot of relative speed."""
        return self.coefficient * (KN if self.speed_unit == "m/s" else 1.0)


def action_area_radius(v_relative_kn, cfg: ActionAreaConfig):
    """r_a (nm) for a relative speed |v_TS − v_OS| in knots (any shape)."""
    return cfg.d_f_nm + cfg.nm_per_kn * np.asarray(v_relative_kn, dtype=np.float64)
