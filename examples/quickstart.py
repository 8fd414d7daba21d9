"""The Python package in ten lines (README "Python"): trim, linearization, modes, LQR and the
native closed loop at the paper's design condition Ma 8 / 26 km.

usage: python examples/quickstart.py
"""
import numpy as np

import waverider


def main() -> None:
    veh = waverider.Vehicle()                                  # flexible, 3 bending modes
    t = veh.trim(8.0, 26000.0)                                 # x, u, residual
    A, B = veh.linearize(t.x, t.u)                             # MODEL.md (S-10.2), 11 x 11 and 11 x 2
    print(veh.modes(8.0, 26000.0).to_string(index=False))      # the paper's Table 5
    lqr = veh.lqr(8.0, 26000.0)                                # K in u = u* + K (x - x*)
    print("closed-loop max Re:", float(np.max(lqr.E.real)))
    df, summary = waverider.simulate("flexible", "flexible")   # waverider simulate, as a DataFrame
    print(summary["verdict"], f"after {summary['steps']} steps; |x(T) - x*|/s =", summary["e_final"])
    print(f"trim alpha = {t.x[1]:.6f} rad, A is {A.shape}, B is {B.shape}, {len(df)} rows")


if __name__ == "__main__":
    main()
