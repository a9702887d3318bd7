"""The replacement thesis' printed tables for program PG_0 (spec replacement_ux150_bx100l §4.4,
§4.7), shared by the tests. Printed to MATLAB "short g" (5 significant digits); errata noted."""

from __future__ import annotations

import numpy as np

# Table 4.1: converted BX100L program values for PG_0 [deg] (J6 copied from the UX150; step 6 J6
# printed "-15541" is -1.5541, spec §4.2).
TABLE_4_1 = np.array([
    [50, -29.019, -72.326, 1.2901, -46.636, -56.7579],
    [7.0538, -4.2246, -62.149, 2.5132, -31.737, 12.4232],
    [30.044, -18.754, -35.055, 0.95294, -71.432, 57.8569],
    [27.247, -4.133, -46.101, 0.41733, -46.71, 60.6986],
    [-2.2673, -10.141, -55.023, -0.694, -42.131, 91.2362],
    [15.932, -23.78, -70.579, 1.5557, -49.258, -1.5541],
    [7.4303, -30.106, -76.198, 1.2768, -44.313, -22.2872],
])
# Table 4.9: UX150 TCP (frame 5B) for PG_0, [mm] and [deg] (R about Z, P about Y, Y about X).
TABLE_4_9 = np.array([
    [-544.18, 448.37, 491.42, 139.18, -0.051082, -179],
    [-125.67, 967.33, 386.86, 94.678, -0.30894, -179.05],
    [-558.83, 954.15, 1135.6, 119.89, -2.2662, -179.04],
    [-554.68, 1073.1, 659.2, 116.95, -1.3216, -179.7],
    [44.749, 1061.8, 590.3, 88.282, -2.985, 179.54],
    [-203.65, 687.9, 476.85, 104.83, 6.0686, -179.01],
    [-88.858, 642.1, 429.5, 96.428, 0.4135, -179.21],
])
# Table 4.10: BX100L TCP (frame 5B) for PG_0 [mm, deg], as printed. Step 2 yaw is printed
# -178.067, an erratum: the thesis' own algorithm gives -178.666 (spec §4.7, App. B #17).
TABLE_4_10 = np.array([
    [-543.93, 448.66, 491.41, 139.11, -0.049994, -179.06],
    [-128.11, 967.13, 386.91, 94.917, -0.31369, -178.067],
    [-558.55, 954.3, 1135.6, 119.74, -2.2638, -179.08],
    [-554.75, 1073.1, 659.2, 116.96, -1.3217, -179.69],
    [44.988, 1061.7, 590.3, 88.248, -2.9852, 179.51],
    [-204.1, 687.78, 476.86, 104.91, 6.0671, -178.93],
    [-89.43, 642.03, 429.51, 96.517, 0.4122, -179.11],
])
ERRATUM = (1, 5)                        # (step 2, yaw) of Table 4.10
ERRATUM_MODEL_VALUE = -178.666
TABLE_4_10_CORRECTED = TABLE_4_10.copy()
TABLE_4_10_CORRECTED[ERRATUM] = ERRATUM_MODEL_VALUE


def close_to_printed(actual: float, printed: float, angle: bool = False) -> bool:
    """``actual`` equals the printed value within half a unit of its 5th significant digit;
    an angle [deg] is compared modulo 360 (-180 and 180 are one angle)."""
    diff = actual - printed
    if angle:
        diff = (diff + 180.0) % 360.0 - 180.0
    return abs(diff) <= 0.5 * 10 ** (np.floor(np.log10(abs(printed))) - 4) * (1 + 1e-9)
