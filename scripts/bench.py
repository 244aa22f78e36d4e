#!/usr/bin/env python3
"""make bench: headless case 1 speed, with the per-step cost of plant and controller.

Ratios are measured in this one run; nothing here gates CI.
"""
import time

import numpy as np

from auv_afhsmc.core.config import run_config
from auv_afhsmc.core.control import make_law
from auv_afhsmc.core.plant import Plant
from auv_afhsmc.core.simulation import simulate


def per_step(fn, n=2000):
    t0 = time.perf_counter()
    for _ in range(n):
        fn()
    return (time.perf_counter() - t0) / n * 1e6


def main() -> None:
    cfg = run_config('case1')
    for law in ('pid', 'afhsmc'):
        c = {**cfg, 'controller': {**cfg['controller'], 'law': law}}
        t0 = time.perf_counter()
        simulate(c, 120.0)
        wall = time.perf_counter() - t0
        print(f'{law}: real-time factor: {120.0 / wall:.0f}')
    plant = Plant(cfg['plant'])
    plant.set_command(np.array([10.0, 0.0, -5.0, 1.0]))
    us_plant = per_step(lambda: plant.advance(0.01))
    law = make_law({**cfg['controller'], 'law': 'afhsmc'})
    eta, nu = np.zeros(4), np.zeros(4)
    eta_d, zero = np.array([11.0, 8.0, -5.0, 0.6]), np.zeros(4)
    us_ctrl = per_step(lambda: law.step(0.0, eta, nu, eta_d, zero))
    print(f'plant step: {us_plant:.1f} us, controller step (afhsmc): {us_ctrl:.1f} us, '
          f'controller/plant ratio {us_ctrl / us_plant:.2f}')


if __name__ == '__main__':
    main()
