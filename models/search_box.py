"""The box of the geometry search (:mod:`models.optimisation`), relative to a start layout.

The search varies the double-concentric layout of Fig. 8 (:data:`DESIGN_VARIABLES`).
Its box is the same for every class of simulator *relative to the class's start
layout*: each radius spans the same multiples of the start's radius, the neutral
height the same multiples of the start's neutral height, the fore joints' height the
same fraction of the base radius; the pair spacing angles and the neutral stroke
fraction, which have no size, keep one range. The multiples are those of the box the
paper's search used around the Wright Flyer's baseline (0.75 m and 0.5 m joint circles,
0.6 m neutral height, 20 cm stroke; Advani, Hosman et al., Fig. 13): base radius
0.53–1.47 ×, platform radius 0.5–1.6 ×, neutral height 0.58–1.67 ×, fore joints'
height ±0.4 × the base radius.

A 12 t transport cab on 1.5 m actuators has joint circles of 2.5 m and 1.8 m, a third
of what the Wright Flyer's proportions scaled by the stroke would give: a box fixed in
stroke-scaled metres leaves such a start outside it.

Lengths are in the search's normalised units: metres at the 20 cm reference stroke
(:data:`REFERENCE_STROKE_M`), scaled by stroke / reference when a layout is built.

Examples
--------
>>> SearchBox().bounds() == list(DESIGN_VARIABLES.values())
True
>>> low, high = SearchBox(2.5, 1.8, 2.9, 1.524).bounds()[0]  # base radius fore, normalised
>>> round(low * 1.524 / 0.2, 3), round(high * 1.524 / 0.2, 3)  # metres at 1.524 m
(1.333, 3.667)
"""

from __future__ import annotations

from dataclasses import dataclass

from cuebench.pilot.validation import InputError, require_positive

__all__ = ["DESIGN_VARIABLES", "REFERENCE_STROKE_M", "SearchBox"]

#: The stroke that the search's lengths are normalised to [m].
REFERENCE_STROKE_M = 0.2

#: The layout variables and their box around :class:`SearchBox`'s default layout
#: (the Wright Flyer baseline's), [m] at the reference stroke or [rad].
DESIGN_VARIABLES: dict[str, tuple[float, float]] = {
    "base_radius_fore_m": (0.40, 1.10),
    "base_radius_aft_m": (0.40, 1.10),
    "platform_radius_fore_m": (0.25, 0.80),
    "platform_radius_aft_m": (0.25, 0.80),
    "base_pair_spacing_fore_rad": (0.10, 1.00),
    "base_pair_spacing_aft_rad": (0.10, 1.00),
    "platform_pair_spacing_fore_rad": (0.15, 1.20),
    "platform_pair_spacing_aft_rad": (0.15, 1.20),
    "base_height_fore_m": (-0.30, 0.30),
    "neutral_height_m": (0.35, 1.00),
    "neutral_stroke_fraction": (0.15, 0.85),
}

#: What each variable's range scales with (None: a range without size).
_SCALES_WITH = {
    "base_radius_fore_m": "base_radius_m",
    "base_radius_aft_m": "base_radius_m",
    "platform_radius_fore_m": "platform_radius_m",
    "platform_radius_aft_m": "platform_radius_m",
    "base_height_fore_m": "base_radius_m",
    "neutral_height_m": "neutral_height_m",
}


@dataclass(frozen=True)
class SearchBox:
    """The search's box around a start layout (module docstring).

    Attributes
    ----------
    base_radius_m, platform_radius_m : float
        The start layout's lower and upper joint-circle radii [m].
    neutral_height_m : float
        The start layout's neutral height [m].
    stroke_m : float
        The stroke those lengths belong to [m].
    """

    base_radius_m: float = 0.75
    platform_radius_m: float = 0.5
    neutral_height_m: float = 0.6
    stroke_m: float = REFERENCE_STROKE_M

    def __post_init__(self) -> None:
        for name in ("base_radius_m", "platform_radius_m", "neutral_height_m", "stroke_m"):
            require_positive(f"search box {name}", getattr(self, name), InputError)

    @classmethod
    def around(cls, variables_m: dict[str, float], stroke_m: float) -> SearchBox:
        """The box around a layout given by its variables in metres at ``stroke_m``
        (fore and aft radii averaged, lengths to the micrometre: a stored layout's
        joints carry rounding of about 1e-7 m, which should not move the box)."""
        def micrometres(value: float) -> float:
            return round(value, 6)

        return cls(micrometres(0.5 * (variables_m["base_radius_fore_m"]
                                      + variables_m["base_radius_aft_m"])),
                   micrometres(0.5 * (variables_m["platform_radius_fore_m"]
                                      + variables_m["platform_radius_aft_m"])),
                   micrometres(variables_m["neutral_height_m"]), micrometres(stroke_m))

    def bounds(self) -> list[tuple[float, float]]:
        """The (low, high) of each of :data:`DESIGN_VARIABLES`, lengths normalised to
        :data:`REFERENCE_STROKE_M`."""
        default = SearchBox()
        bounds = []
        for name, (low, high) in DESIGN_VARIABLES.items():
            scale = _SCALES_WITH.get(name)
            if scale is not None:
                # to 1e-9: a layout scaled to another stroke keeps its box exactly
                ratio = round((getattr(self, scale) / self.stroke_m)
                              / (getattr(default, scale) / default.stroke_m), 9)
                low, high = low * ratio, high * ratio
            bounds.append((low, high))
        return bounds
