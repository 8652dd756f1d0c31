"""Shared helpers for the quadland binding tests."""

import math

import numpy as np

G = 9.81


class Plant:
    """A point-mass quadrotor z'' = u/m - g (no ground effect) above a sinusoidal platform.

    The acceleration is constant over a control period, so the integration is exact.
    Contact (gap <= 0) glues the vehicle to the platform.
    """

    def __init__(self, m=0.5, z0=3.0, amplitude=0.1, freq_hz=0.3, phase=0.0):
        self.m, self.z, self.v, self.t = m, z0, 0.0, 0.0
        self.A, self.w, self.phi = amplitude, 2 * math.pi * freq_hz, phase
        self.contact = None
        self.min_gap = math.inf

    def zd(self, t):
        return self.A * math.sin(self.w * t + self.phi)

    def zd_dot(self, t):
        return self.A * self.w * math.cos(self.w * t + self.phi)

    def gap(self):
        return self.z - self.zd(self.t)

    def step(self, dt, u, n=4):
        """Advances dt with thrust u; returns the mean acceleration over dt."""
        v0 = self.v
        h = dt / n
        a = u / self.m - G
        for _ in range(n):
            self.t += h
            if self.contact is not None:
                self.z, self.v = self.zd(self.t), self.zd_dot(self.t)
                continue
            self.z += self.v * h + 0.5 * a * h * h
            self.v += a * h
            gap = self.gap()
            if gap <= 0.0:
                self.contact = (self.t, self.v - self.zd_dot(self.t))
                self.z, self.v = self.zd(self.t), self.zd_dot(self.t)
            else:
                self.min_gap = min(self.min_gap, gap)
        return (self.v - v0) / dt


def rng(seed=0):
    return np.random.default_rng(seed)
