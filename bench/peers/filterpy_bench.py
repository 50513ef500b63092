"""filterpy: one predict + update of a 4-state Kalman filter with a 2-D measurement (the sizes
of Waymark's filter and Hall fix). Prints the time of one predict + update, in µs."""
import time

import numpy as np
from filterpy.kalman import KalmanFilter

kf = KalmanFilter(dim_x=4, dim_z=2)
kf.x = np.zeros((4, 1))
kf.F = np.eye(4)
kf.F[0, 2], kf.F[1, 2], kf.F[0, 3], kf.F[1, 3], kf.F[2, 3] = -0.0002, 0.002, 1e-6, 1e-6, -0.01
kf.H = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]])
kf.P *= 1e-4
kf.R *= 9e-6
kf.Q = np.eye(4) * 1e-8
z = np.array([[1e-4], [-2e-4]])
n = 20000
for _ in range(1000):
    kf.predict()
    kf.update(z)
start = time.perf_counter()
for _ in range(n):
    kf.predict()
    kf.update(z)
print(f"{(time.perf_counter() - start) / n * 1e6:.3f}")
