"""Layout of the kernel's flat buffers.

A compiled model is two flat arrays, ``mf`` (float64) and ``mi`` (int64); a structural
state (one vector λ) likewise ``sf`` and ``si``. The int arrays start with a header of
sizes and offsets at the slots below, which the kernel reads as compile-time constants.
Passing two arrays instead of a tuple of many keeps a compiled call cheap.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

# --- model header (mi[0:MODEL_HEADER]) ----------------------------------------------------
(
    H_N,  # masses
    H_E,  # elastic links (spring-dampers)
    H_NF,  # friction devices
    H_NTL,  # torque loads
    H_NCV,  # speed-curve loads
    H_NDM,  # dampers to the ground
    H_NTC,  # torque converters
    H_NCOLS,  # SRM columns (device moments in the output)
    H_NERR,  # states in the error norm (masses and elastic moments)
    F_J,  # offsets in mf: inertias
    F_ELC,  # elastic columns' coefficients
    F_STIFF,
    F_DAMP,
    F_DMD,  # damper coefficients
    F_FRC,  # friction columns' coefficients
    F_CAP,
    F_SF,  # static factor
    F_AREA,
    I_SK,  # offsets in mi: signal kind, offset in mf, length
    I_SO,
    I_SL,
    I_TLM,  # torque loads: mass, signal
    I_TLS,
    I_CVM,  # curve loads: mass, table offset in mf, table length, scale signal
    I_CVO,
    I_CVL,
    I_CVS,
    I_ELP,  # elastic columns: pointers, mass indices
    I_ELI,
    I_DMM,  # dampers: mass
    I_TCP,  # converters: pump, turbine, table offset in mf, table length
    I_TCT,
    I_TCO,
    I_TCL,
    I_FRP,  # friction columns: pointers, mass indices
    I_FRI,
    I_FRS,  # friction: engagement signal, one-way clutch flag
    I_OWC,
    H_NT,  # friction devices with a temperature state
    I_MUO,  # friction: mu(|slip|) table offset in mf and length (0: none, mu = 1)
    I_MUL,
    I_MTO,  # friction: mu_T(T) table offset and length
    I_MTL,
    I_THS,  # friction: index of the device's temperature in the state (-1: none)
    I_THF,  # thermal devices: their friction device
    F_HC,  # thermal devices: heat capacity, conductance, ambient temperature
    F_HG,
    F_TA,
    H_NG,  # guards: friction devices, then backlash devices
    H_NBL,  # backlash devices (elastic devices with a gap)
    I_BLQ,  # backlash devices: their elastic device
    I_BLM,  # backlash devices: contact state (+1, -1, 0 free), set by the switching logic
    F_GAP,  # elastic devices: half gap c b / 2 in moment units (-1: no backlash)
    H_NTR,  # shift triggers (friction devices whose profile starts on a condition)
    I_TRF,  # triggers: friction device, pointers and state indices of the watched sum,
    I_TRP,  # its coefficients, threshold, sense (+1 fires above, -1 below)
    I_TRI,
    F_TRC,
    F_TRV,
    F_TRS,
    F_TRT,  # friction devices: start of the profile (0; inf armed; the trigger time)
    H_NRL,  # road loads (friction devices with grade and air drag moments)
    I_RLM,  # road loads: their mass; grade moment, air drag coefficient
    F_RLG,
    F_RLK,
    I_MUN,  # friction: the mass whose speed normalises the slip of the mu table (-1: none)
    F_MUN,  # and the floor of that speed (a wheel's slip ratio |Δω| / max(|ω_v|, floor))
    H_NLG,  # lossy gears
    I_LGF,  # lossy gears: their loss device (friction index), mass of link a, SRM column,
    I_LGA,  # driving side (+1 link a, -1 link b; set by the switching logic), loss table
    I_LGC,  # offset in mf (5 columns) and length
    I_LGD,
    I_LGO,
    I_LGL,
    I_FLG,  # friction devices: their lossy gear (-1: none)
    I_LGS,  # lossy gears: the support's mass (a carrier; -1: the ground)
    I_KNS,  # tables over a state (speed curves, converters, friction mu): the piece each is
    # held on during a step (-1: none, looked up), set by the stepper (signals.segment)
    I_LGK,  # lossy gears: the side of each kink of a stuck gear's limits (0: not seen yet)
    I_RLF,  # road loads: their friction device (its moment is the rolling resistance's)
    H_NEB,  # eddy current brakes
    I_EBM,  # eddy current brakes: their mass, excitation signal, temperature state (-1:
    I_EBS,  # none, the temperature is fixed), and 8 numbers each in mf (devices.eddy)
    I_EBT,
    F_EBP,
    MODEL_HEADER,
) = range(85)

# --- structure header (si[0:STRUCT_HEADER]) and workspace layout ---------------------------
(
    S_K,  # independent active constraints (size of the band system)
    S_BW,  # band width
    S_ND,  # locked friction devices dependent on the others (statically indeterminate)
    S_NI,  # rows of the basis involved in those dependencies
    S_LAM,  # offsets in si: λ, G pointers, G rows, active columns, position of a friction
    S_GP,  # device in the basis (-1 if not there), dependent devices, involved rows and
    S_GI,  # their friction device (-1 for a rigid device)
    S_ACT,
    S_POS,
    S_DEP,
    S_INV,
    S_INVF,
    S_S,  # offsets in sf: slip direction, G coefficients, band factor, dependency matrix C
    S_GC,
    S_CB,
    S_C,
    W_F,  # offsets in the float workspace w: M_(j), internal moments (17), friction
    W_M,  # moments of slipping devices, elastic relative speeds, kinetic capacities,
    W_MF,  # right-hand side of (17), static capacities, moments of locked friction
    W_REL,  # devices, moments of the dependent devices, scratch of the split
    W_KIN,
    W_B,
    W_MS,
    W_ML,
    W_MB,  # final moments of the basis columns (after the split)
    W_MD,
    W_SPL,
    S_LGP,  # lossy gears: position of the gear's column in the basis (si), Woodbury terms
    S_LGZ,  # Z0 (K x k) and W (K x K) (sf); workspace: κ - 1, bearing term, the small
    S_LGW,  # system's matrix and right-hand side
    W_LGD,
    W_LGB,
    W_LGQ,
    S_HLD,  # free one-way clutches held at zero slip by the locked set: index (-1: not)
    S_HC,  # ... and their columns in the basis, G_W = G_B c (sf, k per held device)
    S_RD,  # a small set's (17) as one product: R = a^-1 G^T J^-1 (sf, k x n, row-major);
    S_DNS,  # 1 if R is there (else the band factor is used)
    W_LEN,
    STRUCT_HEADER,
) = range(39)

# status codes of kernel.advance()
AT_STOP, CROSSING, BATCH, UNDERFLOW, RESOLVE, CANCELLED = range(6)


class Buffers:
    """Segments of a float and an int buffer; the int buffer starts with a header."""

    def __init__(self, header: int) -> None:
        self.head = [0] * header
        self.f: list[FloatArray] = []
        self.i: list[IntArray] = []
        self.nf = 0
        self.ni = header

    def floats(self, slot: int, values: Any) -> int:
        a = np.asarray(values, dtype=np.float64).ravel()
        off = self.nf
        if slot >= 0:
            self.head[slot] = off
        self.f.append(a)
        self.nf += a.size
        return off

    def ints(self, slot: int, values: Any) -> int:
        a = np.asarray(values, dtype=np.int64).ravel()
        off = self.ni
        self.head[slot] = off
        self.i.append(a)
        self.ni += a.size
        return off

    def arrays(self) -> tuple[FloatArray, IntArray]:
        f = np.concatenate(self.f + [np.zeros(1)])
        i = np.concatenate([np.array(self.head, dtype=np.int64)] + self.i)
        return f, i


# --- the compiled functions' disk cache -------------------------------------------------
# numba keys each cached function by its own file only: after an edit of a device law, a
# caller cached from another file would keep the old law inlined. So the cache of all the
# kernel's files is dropped together whenever any of them changes.
_KERNEL_FILES = ("layout", "signals", "equations", "integrate")


def _refresh_cache() -> None:
    import hashlib
    from pathlib import Path

    root = Path(__file__).parent
    files = [root / f"{name}.py" for name in _KERNEL_FILES]
    files += sorted((root / "devices").glob("*.py"))
    digest = hashlib.sha256(b"".join(f.read_bytes() for f in files if f.exists())).hexdigest()
    caches = [root / "__pycache__", root / "devices" / "__pycache__"]
    stamp = caches[0] / "kernel.sha256"
    try:
        if stamp.exists() and stamp.read_text() == digest:
            return
        for d in caches:
            for f in list(d.glob("*.nbi")) + list(d.glob("*.nbc")):
                f.unlink(missing_ok=True)
        caches[0].mkdir(exist_ok=True)
        stamp.write_text(digest)
    except OSError:  # a read-only install: numba then compiles in memory
        pass


_refresh_cache()
