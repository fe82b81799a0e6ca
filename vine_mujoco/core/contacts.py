"""The contact record: one contact, the same keys on both models."""

from __future__ import annotations


def contact_record(
    segment: int,
    obstacle: int | None,
    distance_m: float,
    point: tuple[float, float],
    normal_force_N: float | None = None,  # noqa: N803 - the unit in the key
    with_segment: int | None = None,
) -> dict:
    """One contact, the same keys on both backends.

    Args:
        segment: Segment ``i`` touches with its end ``i + 1`` (``"ends"``) or its chord;
            -1 is the base (point 0, with self-contact only).
        obstacle: Index of the obstacle touched; None for a self-contact.
        distance_m: Signed distance between the surfaces (m; negative: penetration);
            the analytic model's active constraints sit at 0 (to 1e-6).
        point: The contact point (x, y) in metres.
        normal_force_N: The contact's normal force (N) on MuJoCo; None on the analytic
            backend (its optimiser does not report multipliers).
        with_segment: Self-contact: the other segment, whose end touches segment
            ``segment``'s end (``segment < with_segment``); None for an obstacle.
    """
    return {
        "segment": int(segment),
        "obstacle": None if obstacle is None else int(obstacle),
        "with_segment": None if with_segment is None else int(with_segment),
        "distance_m": float(distance_m),
        "point": [float(point[0]), float(point[1])],
        "normal_force_N": None if normal_force_N is None else float(normal_force_N),
    }
