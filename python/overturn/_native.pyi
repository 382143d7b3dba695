"""Type stubs of the extension module (re-exported by ``overturn``).

Every analysis returns the command's JSON document (``overturn <analysis>
--format json``) as a dict; numeric arrays are numpy ``float64`` arrays.
Keyword options have the study file's names: the command's flag with the
unit suffix (``--increment`` → ``increment_deg``). ``None`` means the
command's default, given here after each option.
"""

import os
from typing import Any, Callable, Dict, List, Literal, Optional, Sequence, Tuple, Union

PathLike = Union[str, os.PathLike[str]]
Document = Dict[str, Any]

class Tractor:
    """A validated tractor (``overturn.tractor.v1``, or a configuration file
    ``overturn.configuration.v1`` with its loads at the chosen positions).
    File units: m, kg, kg·m², N/m; angles in degrees where the file has them."""

    @staticmethod
    def from_file(path: PathLike, positions: Optional[Sequence[str]] = None) -> Tractor:
        """Read a tractor or configuration file (the tractor file a configuration
        names is relative to it). ``positions``: a list of ``"LOAD=POSITION"``
        or ``"POSITION"`` items, as ``--position``."""
    @staticmethod
    def from_toml(text: str, name: str = "tractor (text)") -> Tractor:
        """A tractor from a tractor file's text; ``name`` names it in messages."""
    @staticmethod
    def from_dict(d: Dict[str, Any], name: str = "tractor (dict)") -> Tractor:
        """A tractor from a dict of the tractor file's keys and units (``to_dict``'s form)."""
    def to_dict(self) -> Dict[str, Any]:
        """The tractor file's keys. For a configuration: its tractor file with the
        configuration's name, loads (at the chosen positions) and hitch loads
        added, so that ``from_dict`` builds the same loaded tractor."""
    def to_toml(self) -> str:
        """The tractor file's text (for a configuration: ``to_dict``'s, without comments)."""
    @property
    def name(self) -> str:
        """The file name it is reported under."""
    @property
    def positions(self) -> List[str]:
        """The positions given to ``from_file``."""

    def check(self) -> Document:
        """``overturn check``: mass (kg), CoG (m), axle loads (N), inertia (kg·m²), support polygon (m)."""
    def static(
        self,
        *,
        compliance: bool = False,
        heading_step_deg: float = 1.0,
        curve_step_deg: float = 0.25,
        max_slope_deg: float = 89.0,
        gravity_m_s2: float = 9.80665,
    ) -> Document:
        """``overturn static``: per side the rear-lift, stop-contact and overturn
        angles (deg, classical and general method), the critical slope for every
        heading (deg), longitudinal tipping (deg). ``compliance``: tyre (track)
        compliance; ``heading_step_deg``: heading step of the sweep, deg;
        ``curve_step_deg``: slope step of the contact-force curves, deg;
        ``max_slope_deg``: largest slope searched, deg; ``gravity_m_s2``: m/s²."""
    def turn(
        self,
        *,
        radius_m: Optional[float] = None,
        slope_deg: float = 0.0,
        heading_deg: float = 0.0,
        radii_m: Optional[Tuple[float, float]] = None,
        gravity_m_s2: float = 9.80665,
    ) -> Document:
        """``overturn turn``: critical lateral acceleration (m/s², g) and speed
        (m/s) in a steady turn. ``radius_m``: CoG turning radius for the critical
        speed, m; ``slope_deg``/``heading_deg``: the slope and heading on it, deg;
        ``radii_m``: smallest and largest radius of the curve, m (default 0.5 to
        15 wheelbases)."""
    def backward(
        self,
        *,
        slope_deg: float = 0.0,
        pitch_deg: float = 0.0,
        drawbar_height_m: Optional[float] = None,
        gravity_m_s2: float = 9.80665,
    ) -> Document:
        """``overturn backward``: critical pitch rate (deg/s), front-axle unloading.
        ``slope_deg``: facing uphill, deg; ``pitch_deg``: initial nose-up pitch, deg;
        ``drawbar_height_m``: m (default the rear axle height)."""
    def scale(
        self,
        measured: Union[Tractor, PathLike, None] = None,
        *,
        scale: float,
        material: Optional[str] = None,
        density_kg_m3: Optional[float] = None,
        infill: Optional[float] = None,
        model_mass_kg: Optional[float] = None,
    ) -> Document:
        """``overturn scale``: a 1:``scale`` model's mass properties and ballast.
        ``material`` (pla, abs, petg, steel, …) or ``density_kg_m3``, kg/m³;
        ``infill``: 0–1 (default 1); ``model_mass_kg``: target mass, kg;
        ``measured``: a tractor with a ``[measured]`` block to compare with."""
    def tilt(
        self,
        *,
        side: Literal["both", "right", "left"] = "both",
        increment_deg: float = 0.01,
        coarse_deg: Optional[float] = None,
        ramp_deg_s: Optional[float] = None,
        max_angle_deg: float = 75.0,
        contact: Literal["file", "no-sideslip", "realistic"] = "file",
        friction: Optional[float] = None,
        track_points: Optional[int] = None,
        step_s: Optional[float] = None,
        settle_tolerance: float = 2e-5,
        long_steps: float = 16.0,
    ) -> Document:
        """``overturn tilt``: dynamic tilt-table test; lift-off, axle-stop and
        overturn angles per side (deg). ``increment_deg``: table increment, deg;
        ``coarse_deg``: coarse increment, deg; ``ramp_deg_s``: continuous ramp
        instead, deg/s; ``max_angle_deg``: deg; ``friction``: table surface;
        ``step_s``: integration step, s; ``settle_tolerance``: fraction of g;
        ``long_steps``: the longest step of a fall, in regular steps (1: none;
        a tractor whose front axle pivots takes none)."""
    def drive(
        self,
        *,
        test: Optional[Literal["min-turning-radius"]] = None,
        left_track_kmh: Optional[float] = None,
        right_track_kmh: Optional[float] = None,
        speed_kmh: Optional[float] = None,
        steer_deg: Optional[float] = None,
        full_lock: bool = False,
        duration_s: float = 20.0,
        ramp_s: float = 1.0,
        fit_after_s: Optional[float] = None,
        slope_deg: float = 0.0,
        heading_deg: float = 0.0,
        contact: Literal["file", "no-sideslip", "realistic"] = "file",
        friction: Optional[float] = None,
        track_points: Optional[int] = None,
        step_s: Optional[float] = None,
    ) -> Document:
        """``overturn drive``: driving test on a plane; turning radius (m), contact
        forces (N). Speeds in km/h, ``steer_deg`` (+ = left) in deg, times in s,
        ``slope_deg``/``heading_deg`` in deg."""
    def handling(
        self,
        scenario: Union[str, PathLike, Dict[str, Any]],
        *,
        speed_m_s: Optional[float] = None,
        steer_deg: Optional[float] = None,
        brake_force_n: Optional[float] = None,
        duration_s: Optional[float] = None,
        soil: Optional[str] = None,
        cone_index_kpa: Optional[float] = None,
        friction: Optional[float] = None,
        step_ms: Optional[float] = None,
        step_control: Optional[str] = None,
        gravity_m_s2: Optional[float] = None,
    ) -> Document:
        """``overturn handling``: a manoeuvre in time; braking distance (m), largest
        lateral acceleration (m/s²), overturn margin. ``scenario``: a preset
        (straight-acceleration, braking, step-steer, j-turn, steady-circle), a
        scenario file's path, or its keys as a dict. ``speed_m_s``: m/s;
        ``steer_deg``: deg, + = left; ``brake_force_n``: N; ``duration_s``: s;
        ``soil``: tarmac, unpaved_road, firm_soil, tilled_soil, soft_soil,
        high_grip; ``cone_index_kpa``: kPa; ``step_ms``: RK4 grid step, ms;
        ``step_control``: "adaptive" (default) or "fixed"; ``gravity_m_s2``."""
    def impact(
        self,
        scenario: Union[str, PathLike, Dict[str, Any], None] = None,
        compare_impulse: bool = False,
        *,
        bank_height_m: Optional[float] = None,
        face_angle_deg: Optional[float] = None,
        top_slope_deg: Optional[float] = None,
        lower_slope_deg: Optional[float] = None,
        slope_deg: Optional[float] = None,
        soil: Optional[str] = None,
        roll_to: Optional[Literal["right", "left"]] = None,
        start: Optional[Literal["tipping", "upright"]] = None,
        roll_rate_deg_s: Optional[float] = None,
        forward_speed_m_s: Optional[float] = None,
        duration_s: Optional[float] = None,
        step_before_s: Optional[float] = None,
        step_after_s: Optional[float] = None,
        restitution: Optional[float] = None,
    ) -> Document:
        """``overturn impact``: roll-plane overturn and impact; ROPS energy (J),
        half-rolls, contact forces (N). ``scenario``: ``"bank"`` (default) or
        ``"slope"``, a scenario file's path, or its keys as a dict; bank options
        in m and deg, ``slope_deg`` in deg, ``roll_rate_deg_s`` in deg/s,
        ``forward_speed_m_s`` in m/s, times in s. ``compare_impulse``: also run
        the plastic-impulse model (``restitution``)."""

def cog(weighings: Union[PathLike, Dict[str, Any]]) -> Document:
    """``overturn cog``: CoG (m) from a weighing record (``overturn.weighing.v1``,
    a path or its keys as a dict), with its uncertainty (m)."""

def option_names(analysis: str) -> List[str]:
    """The keyword options of an analysis (``"static"``, ``"tilt"``, …)."""

def study_bundle(study: Union[PathLike, Dict[str, Any]], base_dir: Optional[PathLike] = None) -> str: ...
def study_info(bundle: str) -> Tuple[int, str, str]: ...
def run_study(
    bundle: str, threads: Optional[int] = None, progress: Optional[Callable[[int, int], None]] = None
) -> Tuple[bytes, Dict[str, Any], Dict[str, int]]: ...
def run_shard(bundle: str, index: int, count: int, threads: Optional[int] = None) -> bytes: ...
def shard_cases(bundle: str, index: int, count: int) -> List[int]: ...
def merge_shards(bundle: str, shards: List[bytes]) -> Tuple[bytes, Optional[Dict[str, Any]], List[int]]: ...
