"""How the printed lines say a quantity: one function per kind, so every line says it alike."""


def distance(metres: float) -> str:
    """A distance [m] as printed: in centimetres below 1 m (two decimals: a tracked flight's
    end error), in metres from 1 m up (a flight that strayed: 131.41 m, not 13141.22 cm)."""
    if abs(metres) < 1.0:
        return f"{100 * metres:.2f} cm"
    return f"{metres:.2f} m"
