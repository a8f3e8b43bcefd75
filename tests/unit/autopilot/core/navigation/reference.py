"""Matrix references for the scalar filters' tests: F P F' + Q and the Kalman update in NumPy."""

import numpy as np


def propagate(P: np.ndarray, F: np.ndarray, Q: np.ndarray) -> np.ndarray:
    return F @ P @ F.T + Q


def update(P: np.ndarray, x: np.ndarray, H: np.ndarray, R: float, z: float):
    S = (H @ P @ H.T).item() + R
    K = (P @ H.T) / S
    return x + (K * (z - (H @ x).item())).ravel(), P - K @ H @ P


def spd(draw_values: list[float], n: int) -> np.ndarray:
    """A symmetric positive definite n x n matrix from n*n numbers."""
    A = np.array(draw_values).reshape(n, n)
    return A @ A.T + 0.1 * np.eye(n)
