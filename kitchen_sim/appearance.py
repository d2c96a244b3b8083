"""Colours of the kitchen, one per object type, chosen so frames are legible at 128x128.

Small objects get saturated, distinct colours (a copper pan stands out on a black cooktop, a red apple
on a grey counter); furniture gets muted ones. Values are RGBA in 0..1 as PyBullet expects.
"""

from __future__ import annotations

__all__ = ["COLOURS", "colour"]

COLOURS: dict[str, tuple[float, float, float, float]] = {
    # small objects
    "Pan": (0.78, 0.40, 0.16, 1.0),
    "Pot": (0.42, 0.52, 0.70, 1.0),
    "Bowl": (0.20, 0.50, 0.90, 1.0),
    "Plate": (0.98, 0.98, 0.98, 1.0),
    "Mug": (0.96, 0.78, 0.10, 1.0),
    "Cup": (0.45, 0.85, 0.88, 1.0),
    "Apple": (0.85, 0.06, 0.06, 1.0),
    "Egg": (0.98, 0.93, 0.78, 1.0),
    "Bread": (0.72, 0.48, 0.22, 1.0),
    "Fork": (0.30, 0.30, 0.36, 1.0),
    "Spoon": (0.52, 0.52, 0.60, 1.0),
    # furniture and appliances
    "CounterTop": (0.86, 0.86, 0.83, 1.0),
    "Cabinet": (0.52, 0.36, 0.22, 1.0),
    "IslandCabinet": (0.36, 0.42, 0.36, 1.0),
    "Stove": (0.70, 0.71, 0.74, 1.0),
    "Cooktop": (0.07, 0.07, 0.08, 1.0),
    "StoveBurner": (0.20, 0.20, 0.22, 1.0),
    "BurnerCoil": (0.62, 0.12, 0.06, 1.0),
    "Knob": (0.10, 0.10, 0.10, 1.0),
    "Fridge": (0.90, 0.92, 0.95, 1.0),
    "FridgeInside": (0.80, 0.86, 0.90, 1.0),
    "Shelf": (0.70, 0.78, 0.84, 1.0),
    "Handle": (0.40, 0.42, 0.45, 1.0),
    "Sink": (0.62, 0.66, 0.70, 1.0),
    "Basin": (0.32, 0.36, 0.42, 1.0),
    "Microwave": (0.22, 0.22, 0.24, 1.0),
    "Window": (0.03, 0.03, 0.06, 1.0),
    "Toaster": (0.78, 0.78, 0.82, 1.0),
    "Slot": (0.05, 0.05, 0.05, 1.0),
    # room
    "Floor": (0.74, 0.70, 0.63, 1.0),
    "Wall": (0.93, 0.90, 0.80, 1.0),
    "Backsplash": (0.62, 0.76, 0.80, 1.0),
    "Ceiling": (0.96, 0.96, 0.95, 1.0),
    "Agent": (1.0, 0.0, 0.0, 1.0),
}


def colour(kind: str) -> tuple[float, float, float, float]:
    """RGBA colour of ``kind`` (an object type or a furniture part); grey for anything unknown."""
    return COLOURS.get(kind, (0.5, 0.5, 0.5, 1.0))
