r"""The omni paper's printed appendix model (M, C, G of eq. 23), compiled: a twin of
:mod:`mmdyn.papers.omni`.

The reproduction runs the paper's printed model as a plant and as a controller's model:
≈ 180 000 evaluations of its ~300 printed products of sines and cosines, each a numpy
scalar operation in the reference module (≈ 0.4 ms an evaluation).  This module evaluates
the same entries in one kernel call.  The formulas are the printed module's, rewritten
mechanically and nothing else:

* ``Isym["I1xx"]`` … is the local ``I1xx`` …, and every other symbol a local of the same name
  (the packed parameter vector :data:`OMNI_PAPER_SYMBOLS`, unpacked at the top);
* ``out[i, j]`` is ``Mo[i, j]`` / ``Co[i, j]`` and G's entries ``Go[i]``;
* ``x**2`` is ``x**two`` with ``two`` = 2.0 read from the parameter vector at run time: the
  reference's ``x**2`` (a Python float or a numpy scalar) calls libm's ``pow``, which is not
  always the correctly rounded ``x*x`` that numba makes of a literal square (≈ 1 in 1000
  arguments differ in the last bit); a run-time exponent keeps the ``pow`` call.

Every sum keeps the printed order of its terms (numba, like Python, evaluates left to right
and does not reassociate without fastmath), and ``np.sin``/``np.cos`` are libm's in both, so
the twin's entries are bit-identical to the printed module's (``tests/test_omni_twin.py``
checks them ≤ 1e-12 relative — in practice equal — at many seeded random states).  The
matrix algebra of (26) stays in numpy (in :mod:`mmdyn.papers.omni`): only the entries are here.

:func:`omni_paper_twin` ``(symbols) -> OmniPaperTwin | None`` is the entry point (None
without numba: the caller keeps the printed module).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from numpy import cos as c
from numpy import sin as s

from ..exceptions import ParameterError
from .kernel import HAVE_NUMBA, kernel

__all__ = ["OMNI_PAPER_SYMBOLS", "OmniPaperTwin", "omni_paper_twin"]

#: The paper's symbols (Table I) in the order of the packed parameter vector.
OMNI_PAPER_SYMBOLS: tuple[str, ...] = (
    "m0", "m1", "m2", "m3", "m4", "m5", "I0zz",
    "I1xx", "I1yy", "I1zz", "I1xy", "I1xz", "I1yz",
    "I2xx", "I2yy", "I2zz", "I2xy", "I2xz", "I2yz",
    "I3xx", "I3yy", "I3zz", "I3xy", "I3xz", "I3yz",
    "I4xx", "I4yy", "I4zz", "I4xy", "I4xz", "I4yz",
    "I5xx", "I5yy", "I5zz", "I5xy", "I5xz", "I5yz",
    "l1", "l2", "l4", "lmx",
    "pc1x", "pc2x", "pc3x", "pc4x", "pc5x",
    "pc1z", "pc2z", "pc3z", "pc4z", "pc5z",
    "g",
)  # fmt: skip


@kernel
def _mcg(prm: np.ndarray, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(M, C, G) of the appendix at ``q = [x, y, φ, q1, q2, q3]`` and ``qd = [η_m; ϑ̇]``
    (as :func:`mmdyn.papers.omni.M`, ``C``, ``G``); ``prm``: :data:`OMNI_PAPER_SYMBOLS`, then 2.0."""
    Mo = np.zeros((6, 6))
    Co = np.zeros((6, 6))
    Go = np.zeros(6)
    m0, m1, m2, m3, m4, m5 = prm[0], prm[1], prm[2], prm[3], prm[4], prm[5]
    I0zz, I1xx, I1yy, I1zz, I1xy, I1xz = prm[6], prm[7], prm[8], prm[9], prm[10], prm[11]
    I1yz, I2xx, I2yy, I2zz, I2xy, I2xz = prm[12], prm[13], prm[14], prm[15], prm[16], prm[17]
    I2yz, I3xx, I3yy, I3zz, I3xy, I3xz = prm[18], prm[19], prm[20], prm[21], prm[22], prm[23]
    I3yz, I4xx, I4yy, I4zz, I4xy, I4xz = prm[24], prm[25], prm[26], prm[27], prm[28], prm[29]
    I4yz, I5xx, I5yy, I5zz, I5xy, I5xz = prm[30], prm[31], prm[32], prm[33], prm[34], prm[35]
    I5yz, l1, l2, l4, lmx, pc1x = prm[36], prm[37], prm[38], prm[39], prm[40], prm[41]
    pc2x, pc3x, pc4x, pc5x, pc1z, pc2z = prm[42], prm[43], prm[44], prm[45], prm[46], prm[47]
    pc3z, pc4z, pc5z, g = prm[48], prm[49], prm[50], prm[51]
    two = prm[52]  # 2.0, read at run time: ``x**two`` is libm's pow, as the printed ``x**2``
    q1, q2, q3 = q[3], q[4], q[5]
    dphi, dq1, dq2, dq3 = qd[2], qd[3], qd[4], qd[5]
    ms = m0 + m1 + m2 + m3 + m4 + m5
    # ---- M (appendix), as printed
    Mo[0, 0] = ms
    # M_12 = M_21 = M_24 = M_42 = M_25 = M_26 = M_62 = 0
    Mo[0, 2] = Mo[2, 0] = m1 * pc1z + m2 * pc2z + m3 * pc3z + m4 * pc4z + m5 * pc5z
    Mo[0, 3] = Mo[3, 0] = -s(q1) * (l1 * m4 + l1 * m5 + m1 * pc1x + m3 * pc3x)
    Mo[0, 4] = Mo[4, 0] = (
        l4 * m5 * s(q2) - l2 * m3 * s(q2) - m2 * pc2x * s(q2) + m4 * pc4x * s(q2) + m5 * pc5x * s(q2 + q3)
    )
    Mo[0, 5] = Mo[5, 0] = m5 * pc5x * s(q2 + q3)
    Mo[1, 1] = ms
    Mo[1, 2] = Mo[2, 1] = (
        lmx * m1 + lmx * m2 + lmx * m3 + lmx * m4 + lmx * m5
        - m5 * pc5x * c(q2 + q3) + l1 * m4 * c(q1) + l2 * m3 * c(q2) + l1 * m5 * c(q1)
        - l4 * m5 * c(q2) + m1 * pc1x * c(q1) + m2 * pc2x * c(q2) + m3 * pc3x * c(q1)
        - m4 * pc4x * c(q2)
    )  # fmt: skip
    Mo[2, 2] = (
        I0zz + I1xx + I2xx + I3xx + I4xx + I5xx / 2 + I5yy / 2
        + lmx**two * m1 + lmx**two * m2 + lmx**two * m3 + lmx**two * m4 + lmx**two * m5
        + m1 * pc1z**two + m2 * pc2z**two + m3 * pc3z**two + m4 * pc4z**two + m5 * pc5x**two / 2 + m5 * pc5z**two
        - I1xx * c(q1)**two + I1yy * c(q1)**two
        - I2xx * c(q2)**two + I2yy * c(q2)**two
        - I3xx * c(q1)**two + I3yy * c(q1)**two
        - I4xx * c(q2)**two + I4yy * c(q2)**two
        + I1xy * s(2 * q1) + I2xy * s(2 * q2) + I3xy * s(2 * q1) + I4xy * s(2 * q2)
        - I5xx * c(2 * q2 + 2 * q3) / 2 + I5yy * c(2 * q2 + 2 * q3) / 2
        + I5xy * s(2 * q2 + 2 * q3)
        + l1**two * m4 * c(q1)**two + l2**two * m3 * c(q2)**two + l1**two * m5 * c(q1)**two + l4**two * m5 * c(q2)**two
        + m1 * pc1x**two * c(q1)**two + m2 * pc2x**two * c(q2)**two + m3 * pc3x**two * c(q1)**two
        + m4 * pc4x**two * c(q2)**two + m5 * pc5x**two * c(2 * q2 + 2 * q3) / 2
        - l1 * l4 * m5 * c(q1 + q2) + l2 * m3 * pc3x * c(q1 + q2)
        - l1 * m4 * pc4x * c(q1 + q2) - 2 * lmx * m5 * pc5x * c(q2 + q3)
        - l1 * m5 * pc5x * c(q1 - q2 - q3)
        + 2 * l1 * lmx * m4 * c(q1) + 2 * l2 * lmx * m3 * c(q2) + 2 * l1 * lmx * m5 * c(q1)
        - 2 * l4 * lmx * m5 * c(q2) + l4 * m5 * pc5x * c(q3) + 2 * lmx * m1 * pc1x * c(q1)
        + 2 * lmx * m2 * pc2x * c(q2) + 2 * lmx * m3 * pc3x * c(q1) - 2 * lmx * m4 * pc4x * c(q2)
        - l1 * m5 * pc5x * c(q1 + q2 + q3) - l1 * l4 * m5 * c(q1 - q2)
        + l2 * m3 * pc3x * c(q1 - q2) - l1 * m4 * pc4x * c(q1 - q2)
        + l4 * m5 * pc5x * c(2 * q2 + q3)
    )  # fmt: skip
    Mo[2, 3] = Mo[3, 2] = (
        I1yz * c(q1) + I3yz * c(q1) + I1xz * s(q1) + I3xz * s(q1)
        - l1 * m4 * pc4z * s(q1) - l1 * m5 * pc5z * s(q1) - m1 * pc1x * pc1z * s(q1)
        - m3 * pc3x * pc3z * s(q1)
    )  # fmt: skip
    Mo[2, 4] = Mo[4, 2] = -(
        I5yz * c(q2 + q3) + I5xz * s(q2 + q3) - I2yz * c(q2)
        + I4yz * c(q2) - I2xz * s(q2) + I4xz * s(q2) - m5 * pc5x * pc5z * s(q2 + q3)
        + l2 * m3 * pc3z * s(q2) - l4 * m5 * pc5z * s(q2) + m2 * pc2x * pc2z * s(q2)
        - m4 * pc4x * pc4z * s(q2)
    )  # fmt: skip
    Mo[2, 5] = Mo[5, 2] = -(I5yz * c(q2 + q3) + I5xz * s(q2 + q3) - m5 * pc5x * pc5z * s(q2 + q3))
    Mo[3, 3] = I1zz + I3zz + l1**two * m4 + l1**two * m5 + m1 * pc1x**two + m3 * pc3x**two
    Mo[3, 4] = Mo[4, 3] = -(
        l1 * m5 * pc5x * c(q1 - q2 - q3) + l1 * l4 * m5 * c(q1 - q2)
        - l2 * m3 * pc3x * c(q1 - q2) + l1 * m4 * pc4x * c(q1 - q2)
    )  # fmt: skip
    Mo[3, 5] = Mo[5, 3] = -l1 * m5 * pc5x * c(q1 - q2 - q3)
    Mo[4, 4] = (
        m3 * l2**two + m5 * l4**two + 2 * m5 * c(q3) * l4 * pc5x + m2 * pc2x**two + m4 * pc4x**two + m5 * pc5x**two
        + I2zz + I4zz + I5zz
    )  # fmt: skip
    Mo[4, 5] = Mo[5, 4] = m5 * pc5x**two + l4 * m5 * c(q3) * pc5x + I5zz
    Mo[5, 5] = m5 * pc5x**two + I5zz
    # ---- C (appendix), as printed
    # C_11 = C_13 = C_22 = C_25 = C_41 = C_44 = C_51 = C_61 = C_66 = 0
    Co[0, 1] = -dphi * ms
    Co[0, 3] = -c(q1) * (l1 * m4 + l1 * m5 + m1 * pc1x + m3 * pc3x) * dq1
    Co[0, 4] = (
        m5 * pc5x * c(q2 + q3) - l2 * m3 * c(q2) + l4 * m5 * c(q2) - m2 * pc2x * c(q2) + m4 * pc4x * c(q2)
    ) * dq2
    Co[0, 5] = m5 * pc5x * c(q2 + q3) * dq3 + 2 * m5 * pc5x * c(q2 + q3) * dq2
    Co[1, 0] = dphi * ms
    Co[1, 2] = dq2 * (
        l4 * m5 * s(q2) - l2 * m3 * s(q2) - m2 * pc2x * s(q2) + m4 * pc4x * s(q2) + m5 * pc5x * s(q2 + q3)
    )
    Co[1, 3] = -dphi * s(q1) * (l1 * m4 + l1 * m5 + m1 * pc1x + m3 * pc3x)
    Co[1, 5] = dphi * m5 * pc5x * s(q2 + q3)
    # C_31: "2 l_1 m_x m_i" read as 2 l_mx m_i (OCR of l_{m_x})
    Co[2, 0] = dphi * (
        2 * lmx * m1 + 2 * lmx * m2 + 2 * lmx * m3 + 2 * lmx * m4 + 2 * lmx * m5
        - 2 * m5 * pc5x * c(q2 + q3) + 2 * l1 * m4 * c(q1)
        + 2 * l2 * m3 * c(q2) + 2 * l1 * m5 * c(q1) - 2 * l4 * m5 * c(q2)
        + 2 * m1 * pc1x * c(q1) + 2 * m2 * pc2x * c(q2) + 2 * m3 * pc3x * c(q1)
        - 2 * m4 * pc4x * c(q2)
    )  # fmt: skip
    Co[2, 1] = -dphi * (2 * m1 * pc1z + 2 * m2 * pc2z + 2 * m3 * pc3z + 2 * m4 * pc4z + 2 * m5 * pc5z)
    # C_33: "2 l_1 m_x m_i" read as 2 l_mx m_i (OCR of l_{m_x})
    Co[2, 2] = -(
        I2yy * s(2 * q2) - 2 * I4xy * c(2 * q2) - I2xx * s(2 * q2)
        - 2 * I2xy * c(2 * q2)
        - I4xx * s(2 * q2) + I4yy * s(2 * q2) - 2 * I5xy * c(2 * q2 + 2 * q3)
        - I5xx * s(2 * q2 + 2 * q3) + I5yy * s(2 * q2 + 2 * q3) + l2**two * m3 * s(2 * q2)
        + l4**two * m5 * s(2 * q2) + m2 * pc2x**two * s(2 * q2) + m4 * pc4x**two * s(2 * q2)
        + m5 * pc5x**two * s(2 * q2 + 2 * q3) - l1 * l4 * m5 * s(q1 + q2)
        + l2 * m3 * pc3x * s(q1 + q2) - l1 * m4 * pc4x * s(q1 + q2)
        - 2 * lmx * m5 * pc5x * s(q2 + q3) + l1 * m5 * pc5x * s(q1 - q2 - q3)
        + 2 * l2 * lmx * m3 * s(q2) - 2 * l4 * lmx * m5 * s(q2) + 2 * lmx * m2 * pc2x * s(q2)
        - 2 * lmx * m4 * pc4x * s(q2) - l1 * m5 * pc5x * s(q1 + q2 + q3)
        + l1 * l4 * m5 * s(q1 - q2) - l2 * m3 * pc3x * s(q1 - q2)
        + l1 * m4 * pc4x * s(q1 - q2) + 2 * l4 * m5 * pc5x * s(2 * q2 + q3)
    ) * dq2 - (
        2 * I1xy + 2 * I3xy - 4 * I1xy * c(q1)**two - 4 * I3xy * c(q1)**two
        - I1xx * s(2 * q1) + I1yy * s(2 * q1) - I3xx * s(2 * q1) + I3yy * s(2 * q1)
        + l1**two * m4 * s(2 * q1) + l1**two * m5 * s(2 * q1) + m1 * pc1x**two * s(2 * q1) + m3 * pc3x**two * s(2 * q1)
        + 2 * l1 * lmx * m4 * s(q1) + 2 * l1 * lmx * m5 * s(q1) + 2 * lmx * m1 * pc1x * s(q1)
        + 2 * lmx * m3 * pc3x * s(q1) - 2 * l1 * l4 * m5 * c(q2) * s(q1)
        + 2 * l2 * m3 * pc3x * c(q2) * s(q1) - 2 * l1 * m4 * pc4x * c(q2) * s(q1)
        + 2 * l1 * m5 * pc5x * s(q1) * s(q2) * s(q3)
        - 2 * l1 * m5 * pc5x * c(q2) * c(q3) * s(q1)
    ) * dq1  # fmt: skip
    Co[2, 3] = (
        I1xz * c(q1) + I3xz * c(q1) - I1yz * s(q1) - I3yz * s(q1)
        - l1 * m4 * pc4z * c(q1) - l1 * m5 * pc5z * c(q1) - m1 * pc1x * pc1z * c(q1)
        - m3 * pc3x * pc3z * c(q1)
    ) * dq1  # fmt: skip
    Co[2, 4] = (
        I5yz * s(q2 + q3) - I5xz * c(q2 + q3) + I2xz * c(q2)
        - I4xz * c(q2) - I2yz * s(q2) + I4yz * s(q2) + m5 * pc5x * pc5z * c(q2 + q3)
        - l2 * m3 * pc3z * c(q2) + l4 * m5 * pc5z * c(q2) - m2 * pc2x * pc2z * c(q2)
        + m4 * pc4x * pc4z * c(q2)
    ) * dq2  # fmt: skip
    # C_36: "2 l_1 m_x m_5" read as 2 l_mx m_5 (OCR of l_{m_x})
    Co[2, 5] = (
        (I5yz * s(q2 + q3) - I5xz * c(q2 + q3) + m5 * pc5x * pc5z * c(q2 + q3)) * dq3
        + (2 * I5yz * s(q2 + q3) - 2 * I5xz * c(q2 + q3) + 2 * m5 * pc5x * pc5z * c(q2 + q3)) * dq2
        - dphi * (
            I5yy * s(2 * q2 + 2 * q3) - I5xx * s(2 * q2 + 2 * q3)
            - 2 * I5xy * c(2 * q2 + 2 * q3)
            + m5 * pc5x**two * s(2 * q2 + 2 * q3) - 2 * lmx * m5 * pc5x * s(q2 + q3)
            + l1 * m5 * pc5x * s(q1 - q2 - q3) + l4 * m5 * pc5x * s(q3)
            - l1 * m5 * pc5x * s(q1 + q2 + q3) + l4 * m5 * pc5x * s(2 * q2 + q3)
        )
    )  # fmt: skip
    Co[3, 1] = (2 * l1 * m4 * s(q1) + 2 * l1 * m5 * s(q1) + 2 * m1 * pc1x * s(q1) + 2 * m3 * pc3x * s(q1)) * dphi
    # C_43: its last printed line (after ")φ̇_m") belongs inside the bracket (OCR layout)
    Co[3, 2] = (
        I1yy * s(2 * q1) / 2 - I3xy * c(2 * q1) - I1xx * s(2 * q1) / 2
        - I1xy * c(2 * q1) - I3xx * s(2 * q1) / 2 + I3yy * s(2 * q1) / 2
        + l1**two * m4 * s(2 * q1) / 2 + l1**two * m5 * s(2 * q1) / 2 + m1 * pc1x**two * s(2 * q1) / 2
        + m3 * pc3x**two * s(2 * q1) / 2 - l1 * l4 * m5 * s(q1 + q2) / 2
        + l2 * m3 * pc3x * s(q1 + q2) / 2 - l1 * m4 * pc4x * s(q1 + q2) / 2
        - l1 * m5 * pc5x * s(q1 - q2 - q3) / 2 + l1 * lmx * m4 * s(q1) + l1 * lmx * m5 * s(q1)
        + lmx * m1 * pc1x * s(q1) + lmx * m3 * pc3x * s(q1)
        - l1 * m5 * pc5x * s(q1 + q2 + q3) / 2 - l1 * l4 * m5 * s(q1 - q2) / 2
        + l2 * m3 * pc3x * s(q1 - q2) / 2 - l1 * m4 * pc4x * s(q1 - q2) / 2
    ) * dphi  # fmt: skip
    Co[3, 4] = (
        l2 * m3 * pc3x * s(q1 - q2) - l1 * l4 * m5 * s(q1 - q2)
        - l1 * m5 * pc5x * s(q1 - q2 - q3) - l1 * m4 * pc4x * s(q1 - q2)
    ) * dq2  # fmt: skip
    Co[3, 5] = -l1 * m5 * pc5x * s(q1 - q2 - q3) * dq3 - 2 * l1 * m5 * pc5x * s(q1 - q2 - q3) * dq2
    Co[4, 1] = -(
        2 * l4 * m5 * s(q2) - 2 * l2 * m3 * s(q2) - 2 * m2 * pc2x * s(q2)
        + 2 * m4 * pc4x * s(q2) + 2 * m5 * pc5x * s(q2 + q3)
    ) * dphi  # fmt: skip
    # C_53: its last printed line (after ")φ̇_m") belongs inside the bracket (OCR layout)
    Co[4, 2] = (
        I2yy * s(2 * q2) / 2 - I4xy * c(2 * q2) - I2xx * s(2 * q2) / 2
        - I2xy * c(2 * q2) - I4xx * s(2 * q2) / 2 + I4yy * s(2 * q2) / 2
        - I5xy * c(2 * q2 + 2 * q3) - I5xx * s(2 * q2 + 2 * q3) / 2
        + I5yy * s(2 * q2 + 2 * q3) / 2 + l2**two * m3 * s(2 * q2) / 2 + l4**two * m5 * s(2 * q2) / 2
        + m2 * pc2x**two * s(2 * q2) / 2 + m4 * pc4x**two * s(2 * q2) / 2
        + m5 * pc5x**two * s(2 * q2 + 2 * q3) / 2 - l1 * l4 * m5 * s(q1 + q2) / 2
        + l2 * m3 * pc3x * s(q1 + q2) / 2 - l1 * m4 * pc4x * s(q1 + q2) / 2
        - lmx * m5 * pc5x * s(q2 + q3) + l1 * m5 * pc5x * s(q1 - q2 - q3) / 2
        + l2 * lmx * m3 * s(q2) - l4 * lmx * m5 * s(q2) + lmx * m2 * pc2x * s(q2)
        - lmx * m4 * pc4x * s(q2) - l1 * m5 * pc5x * s(q1 + q2 + q3) / 2
        + l1 * l4 * m5 * s(q1 - q2) / 2 - l2 * m3 * pc3x * s(q1 - q2) / 2
        + l1 * m4 * pc4x * s(q1 - q2) / 2 + l4 * m5 * pc5x * s(2 * q2 + q3)
    ) * dphi  # fmt: skip
    Co[4, 3] = (
        l1 * m5 * pc5x * s(q1 - q2 - q3) + l1 * l4 * m5 * s(q1 - q2)
        - l2 * m3 * pc3x * s(q1 - q2) + l1 * m4 * pc4x * s(q1 - q2)
    ) * dq1  # fmt: skip
    Co[4, 4] = -2 * l4 * m5 * pc5x * s(q3) * dq3
    Co[4, 5] = -l4 * m5 * pc5x * s(q3) * dq3
    Co[5, 1] = -2 * m5 * pc5x * s(q2 + q3) * dphi
    # C_63: not printed (and not among the listed zeros): absent, i.e. 0 as printed
    Co[5, 3] = l1 * m5 * pc5x * s(q1 - q2 - q3) * dq1
    Co[5, 4] = l4 * m5 * pc5x * s(q3) * dq2
    # ---- G (appendix), as printed
    Go[3] = g * (l1 * m4 * c(q1) + l1 * m5 * c(q1) + m1 * pc1x * c(q1) + m3 * pc3x * c(q1))
    Go[4] = -g * (m5 * pc5x * c(q2 + q3) - l2 * m3 * c(q2) + l4 * m5 * c(q2) - m2 * pc2x * c(q2) + m4 * pc4x * c(q2))
    Go[5] = -g * m5 * pc5x * c(q2 + q3)
    return Mo, Co, Go


class OmniPaperTwin:
    """The compiled appendix at fixed parameters: :meth:`terms` gives (M, C, G) as the printed
    ``M(p, q)``, ``C(p, q, qd)``, ``G(p, q)`` do."""

    def __init__(self, symbols: Mapping[str, float]) -> None:
        missing = [n for n in OMNI_PAPER_SYMBOLS if n not in symbols]
        if missing:
            raise ParameterError(f"omni paper twin: no value for the symbols {missing}")
        self.prm = np.array([float(symbols[n]) for n in OMNI_PAPER_SYMBOLS] + [2.0])

    def terms(self, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(M(q), C(q, qd), G(q)) for float vectors ``q`` and ``qd`` of 6 entries (not checked:
        the caller's, :class:`mmdyn.papers.omni.PaperOmniModel`, are)."""
        out: tuple[np.ndarray, np.ndarray, np.ndarray] = _mcg(self.prm, q, qd)
        return out


def omni_paper_twin(symbols: Mapping[str, float]) -> OmniPaperTwin | None:
    """The compiled twin of the printed omni appendix at the paper's ``symbols``
    (:data:`OMNI_PAPER_SYMBOLS`), or None without numba (keep the printed module then)."""
    return OmniPaperTwin(symbols) if HAVE_NUMBA else None
