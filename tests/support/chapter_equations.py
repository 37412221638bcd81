"""The chapter's three-segment equations (eqs. 10.2-10.3) evaluated by hand; not a test module.

Shared by the Zajac-Gordon study tests and the induced-acceleration tests; the numbers are the
bundled spec's (zajac_gordon_3seg), typed in here independently of the derivation.
"""
from __future__ import annotations

import math


def chapter_accelerations(ankle_deg: float, knee_deg: float, torque: float) -> tuple[float, float]:
    """θ̈ of eqs. 10.2–10.3 from the spec's numbers, by hand (independent of the derivation)."""
    m1, c1, i1, l1 = 6.51, 0.244, 0.110, 0.43
    m2, c2, i2 = 61.46, 0.618, 7.09
    I1, I2, Ics = i1 + m1 * c1**2 + m2 * l1**2, i2 + m2 * c2**2, m2 * l1 * c2
    theta1 = math.radians(ankle_deg)
    theta2 = theta1 + math.radians(knee_deg)
    cosine = math.cos(theta1 - theta2)
    beta = (I1 * I2 - Ics**2 * cosine**2) / (I1 * I2)
    # The ankle torque acts on θ1 only (the knee torque is zero).
    t1, t2 = torque, 0.0
    a1 = (t1 / I1 - Ics * cosine / (I1 * I2) * t2) / beta
    a2 = (t2 / I2 - Ics * cosine / (I1 * I2) * t1) / beta
    return a1, a2
