"""Vehicle parameters: BLDC motor, propeller, airframe, and the derived coefficients (the
battery pack and its open-circuit voltage curve: :mod:`~drake_energy.vehicles.battery`).

Plain frozen dataclasses, SI units, no Drake. Every derived quantity (J_L, kappa_b,
kappa_tau, c1..c9, hover speed) is computed here from the physical parameters of the
source table, never typed in.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from ..core.errors import InputError
from ..core.registry import from_data, register, to_data  # noqa: F401 (the names stay here)
from .battery import (LIPO_OCV_CELL_V, LIPO_OCV_SOC, OCV_DEGREE, OCV_KNEE,  # noqa: F401
                      Battery, ocv_fit)

G = 9.8066  # gravity [m/s^2], value used by morbidi2016 (eq. 4)

# The vehicle parameters a sweep varies, with their labels and units (drake_energy.apps.sweep,
# the figures' axis labels).
SWEEP_PARAMETERS = {
    "max-rotor-speed": "maximum rotor speed w_max [rad/s]",
    "max-rotor-accel": "maximum |rotor acceleration| [rad/s^2]",
    "mass": "all-up mass [kg]",
}
RPM = math.pi / 30.0  # [rad/s] per rpm


TUBE_M = 1.0  # default radius [m] of the tube round the planned path a tracked flight
# must stay in (flight.clearance.flown_tube, track --tube)

@dataclass(frozen=True)
class MotorParams:
    """Brushless DC motor, eqs. (1)-(3) of morbidi2016 (Table I for the Phantom 2)."""

    K_V: float  # velocity constant [rpm/V]
    T_f: float  # motor friction torque [N m]
    D_f: float  # viscous damping [N m s/rad]
    R: float  # phase resistance [Ohm]
    m_rot: float  # mass of the rotating part (outrunner bell) [kg]
    r_rot: float  # radius of the rotating part [m]
    inertia_shape: float = 1.0  # J_m = inertia_shape m_rot r_rot^2: 1 thin shell, 1/2 solid [-]

    @property
    def K_E(self) -> float:
        """Voltage constant [V s/rad]: K_E = 9.5493 / K_V with 9.5493 = 60/(2 pi)."""
        return 60.0 / (2.0 * math.pi * self.K_V)

    @property
    def K_T(self) -> float:
        """Torque constant [N m/A]; equals K_E for a BLDC motor (morbidi2016, Sect. II-A)."""
        return self.K_E

    @property
    def J_m(self) -> float:
        """Rotor inertia [kg m^2]: J_m = inertia_shape m_rot r_rot^2.

        morbidi2016 (Sect. IV) uses a thin cylindrical shell (shape 1); morbidi2021 Table I
        a solid cylinder, J_m = M_mot r_rot^2 / 2 (shape 1/2).
        """
        return self.inertia_shape * self.m_rot * self.r_rot**2


def load_inertia(n_B: int, m_B: float, r: float, eps: float) -> float:
    """Propeller (load) inertia J_L = n_B m_B (r - eps)^2 / 4 [kg m^2], morbidi2016 eq. (5)."""
    return 0.25 * n_B * m_B * (r - eps) ** 2


@dataclass(frozen=True)
class PropellerParams:
    """Propeller geometry and aerodynamics, eq. (5) of morbidi2016 (Table I)."""

    n_B: int  # number of blades [-]
    m_B: float  # blade mass [kg]
    r: float  # radius [m]
    eps: float  # offset blade root to hub [m]
    C_T: float  # thrust coefficient [-]
    rho: float = 1.225  # air density [kg/m^3]

    @property
    def area(self) -> float:
        """Disk area A = pi r^2 [m^2]."""
        return math.pi * self.r**2

    @property
    def C_Q(self) -> float:
        """Torque coefficient C_Q = C_T sqrt(C_T/2) [-] (eq. 5)."""
        return self.C_T * math.sqrt(self.C_T / 2.0)

    @property
    def J_L(self) -> float:
        """Load inertia J_L = n_B m_B (r - eps)^2 / 4 [kg m^2] (eq. 5)."""
        return load_inertia(self.n_B, self.m_B, self.r, self.eps)

    @property
    def kappa_b(self) -> float:
        """Thrust factor kappa_b = C_T rho A r^2 [N s^2/rad^2] (eq. 5)."""
        return self.C_T * self.rho * self.area * self.r**2

    @property
    def kappa_tau(self) -> float:
        """Drag-torque factor kappa_tau = C_Q rho A r^3 [N m s^2/rad^2] (eq. 5)."""
        return self.C_Q * self.rho * self.area * self.r**3


@dataclass(frozen=True)
class Airframe:
    """Rigid body of the quadrotor (morbidi2016 Table I for the Phantom 2)."""

    m: float  # mass [kg]
    ell: float  # arm length, motor to centre of mass [m]
    I_x: float  # roll inertia [kg m^2]
    I_y: float  # pitch inertia [kg m^2]
    I_z: float  # yaw inertia [kg m^2]


@dataclass(frozen=True)
class EnergyCoefficients:
    """Motor electrical power per rotor, P = c1 + c2 w + ... + c9 w^2 a [W] (eq. 7)."""

    c1: float  # [W]
    c2: float  # [W/(rad/s)]
    c3: float  # [W/(rad/s)^2]
    c4: float  # [W/(rad/s)^3]
    c5: float  # [W/(rad/s)^4]
    c6: float  # [W/(rad/s^2)]
    c7: float  # [W/(rad/s^2)^2]
    c8: float  # [W/((rad/s)(rad/s^2))]
    c9: float  # [W/((rad/s)^2(rad/s^2))]
    # The constant draw of everything but the motors (flight controller, radio, sensors),
    # once per vehicle, not per rotor [W]: a vehicle file's [airframe] avionics_power.  It
    # lives with the coefficients because every sum of the motors' power reads them
    # (dynamics.total_power / drawn_power, the motors' LeafSystems, the replay).
    avionics_power: float = 0.0

    def as_tuple(self) -> tuple[float, ...]:
        """c1..c9 (the per-rotor coefficients)."""
        return tuple(getattr(self, f"c{i}") for i in range(1, 10))

    @staticmethod
    def from_motor(motor: MotorParams, kappa_tau: float, J: float) -> "EnergyCoefficients":
        """c1..c9 of eq. (7) from the motor constants, drag factor and inertia J = J_m + J_L."""
        R, T_f, D_f, K_T, K_E = motor.R, motor.T_f, motor.D_f, motor.K_T, motor.K_E
        back = 2.0 * R * D_f / K_T + K_E
        return EnergyCoefficients(
            c1=R * T_f**2 / K_T**2,
            c2=T_f / K_T * back,
            c3=D_f / K_T * (R * D_f / K_T + K_E) + 2.0 * R * T_f * kappa_tau / K_T**2,
            c4=kappa_tau / K_T * back,
            c5=R * kappa_tau**2 / K_T**2,
            c6=2.0 * R * J * T_f / K_T**2,
            c7=R * J**2 / K_T**2,
            c8=J / K_T * back,
            c9=2.0 * R * J * kappa_tau / K_T**2,
        )


POWER_MODELS = ("static", "forward-flight")  # a vehicle's power_model


@dataclass(frozen=True)
class ForwardFlight:
    """The forward-flight rotor model's parameters (``models.aero``: momentum theory with the
    airspeed's inflow, profile power growing with the advance ratio, parasite drag, a drive
    efficiency); a vehicle file's ``[forward_flight]`` table, each value's source beside it."""

    radius: float  # rotor radius R [m]
    P0: float  # profile (shaft) power of one rotor at the thrust T_ref in hover [W]
    T_ref: float  # the thrust of one rotor at which P0 holds [N]
    C_T: float  # thrust coefficient of T = C_T rho A (Omega R)^2, for the advance ratio [-]
    CdA: float  # the body's drag area, drag coefficient x frontal area [m^2]
    eta: float  # drive efficiency, shaft power / battery power of the motors [-]
    kappa: float = 1.15  # induced-power factor [-] (Leishman 2006, Sect. 3.3: 1.15)
    k: float = 4.65  # growth of the profile power with mu^2 [-] (Leishman 2006, eq. 5.44)
    c_vrs: float = 0.18  # vortex-ring excess of induced velocity in slow descent [-]
    rho: float = 1.225  # air density [kg/m^3] (ISA sea level)
    source: str = ""  # where the values come from

    def __post_init__(self):
        for name in ("radius", "T_ref", "C_T", "eta", "kappa", "rho"):
            if not (math.isfinite(getattr(self, name)) and getattr(self, name) > 0):
                raise InputError(f"forward_flight {name} must be a finite number > 0, "
                                 f"got {getattr(self, name)!r}")
        for name in ("P0", "CdA", "k", "c_vrs"):
            if not (math.isfinite(getattr(self, name)) and getattr(self, name) >= 0):
                raise InputError(f"forward_flight {name} must be a finite number >= 0, "
                                 f"got {getattr(self, name)!r}")
        if not self.eta <= 1.0:
            raise InputError(f"forward_flight eta (an efficiency) must be in (0, 1], got "
                             f"{self.eta!r}")

    @property
    def area(self) -> float:
        """One rotor's disk area pi R^2 [m^2]."""
        return math.pi * self.radius**2


class _RotorLimits:
    """``with_limits`` shared by the 3D and the planar vehicle; every vehicle class (a
    subclass) is registered for :func:`from_data` (:mod:`drake_energy.core.registry`)."""

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        register(cls)

    def with_limits(self, *, w_max: float | None = None,
                    max_rotor_accel: float | None = None):
        """The same vehicle with other rotor limits [rad/s], [rad/s^2]."""
        v = self
        if w_max is not None:
            if not w_max > 0:
                raise InputError(f"maximum rotor speed must be positive, got {w_max}")
            v = dataclasses.replace(v, w_max=float(w_max))
        if max_rotor_accel is not None:
            if not max_rotor_accel > 0:
                raise InputError(
                    f"maximum rotor acceleration must be positive, got {max_rotor_accel}")
            v = dataclasses.replace(v, max_rotor_accel=float(max_rotor_accel))
        return v


@dataclass(frozen=True)
class Vehicle(_RotorLimits):
    """Everything the dynamics and the energy model need, in SI units.

    Build it from physical parameters with :func:`vehicle_from_physical` (morbidi2016) or give
    the energy coefficients directly (ganchaudhuri Table I).  ``motor`` is ``None`` when only the
    coefficients are known; the electrical quantities (current, voltage) then are unavailable.
    """

    name: str
    airframe: Airframe
    kappa_b: float  # thrust factor [N s^2/rad^2]
    kappa_tau: float  # drag-torque factor [N m s^2/rad^2]
    J: float  # motor + propeller inertia J_m + J_L [kg m^2]
    energy: EnergyCoefficients
    w_max: float  # maximum rotor speed [rad/s]
    motor: MotorParams | None = None
    propeller: PropellerParams | None = None
    g: float = G  # gravity [m/s^2]
    hover_rpm_step: float = 0.0  # round hover speed to this many rpm (0: exact) [rpm]
    max_rotor_accel: float | None = None  # default |rotor acceleration| bound [rad/s^2]
    state_bounds: tuple = ()  # default ((state name, lower, upper), ...) in SI units
    source: str = ""
    drag: tuple = (0.0, 0.0, 0.0)  # linear drag along the body x, y, z axes [1/s]
    wind: tuple = (0.0, 0.0, 0.0)  # velocity of the air it flies in, world frame [m/s]
    reference_drag: tuple = (0.0, 0.0, 0.0)  # drag the flown vehicle meets in wind [1/s]
    radius: float | None = None  # bounding radius about the centre [m] (None: arm + propeller)
    battery: "Battery | None" = None  # its pack (a vehicle file's [battery]); None: unknown
    reference: "Reference | None" = None  # the maker's figure (a file's [reference])
    forward_flight: "ForwardFlight | None" = None  # a file's [forward_flight]; None: static
    power_model: str = "static"  # "static" (eq. 7 alone) or "forward-flight" (models.aero)

    model_name = "quadrotor3d"  # class constant: drake_energy.models.quadrotor3d
    coefficient_letter = "c"  # the energy coefficients c1..c9 (morbidi2016)
    n_rotors = 4  # class constant: rotors of the model (a subclass of another model changes it)

    @property
    def m(self) -> float:
        return self.airframe.m

    @property
    def avionics_power(self) -> float:
        """Constant draw beside the motors [W] (``energy.avionics_power``)."""
        return self.energy.avionics_power

    @property
    def hover_speed_exact(self) -> float:
        """Rotor speed [rad/s] at which n_rotors kappa_b w^2 = m g."""
        return math.sqrt(self.m * self.g / (self.n_rotors * self.kappa_b))

    @property
    def hover_speed(self) -> float:
        """Boundary hover rotor speed [rad/s]: exact, or rounded to ``hover_rpm_step`` rpm."""
        w = self.hover_speed_exact
        if self.hover_rpm_step > 0:
            step = self.hover_rpm_step * RPM
            w = round(w / step) * step
        return w

    @property
    def flies_forward(self) -> bool:
        """Whether the power is the forward-flight model's (``models.aero``)."""
        return self.power_model == "forward-flight"

    def with_power_model(self, name: str) -> "Vehicle":
        """The same vehicle with the power model ``name`` ("static" or "forward-flight")."""
        if name not in POWER_MODELS:
            raise InputError(f"power model '{name}' is not known; known: "
                             + ", ".join(POWER_MODELS))
        if name == "forward-flight" and self.forward_flight is None:
            raise InputError(f"vehicle '{self.name}' has no forward-flight parameters (a "
                             "[forward_flight] table in its file, see vehicles/m100.toml)")
        return dataclasses.replace(self, power_model=name)

    def in_air(self, *, drag=None, wind=None) -> "Vehicle":
        """The same vehicle with body-frame linear drag [1/s] and a constant wind [m/s]."""
        v = self
        for name, value in (("drag", drag), ("wind", wind)):
            if value is None:
                continue
            value = tuple(float(c) for c in value)
            if len(value) != 3 or not all(math.isfinite(c) for c in value):
                raise InputError(f"{name} (--{name}) needs three finite numbers, got {value}")
            if name == "drag" and min(value) < 0:
                raise InputError(f"drag coefficients (--drag) must be >= 0 [1/s], got {value}")
            v = dataclasses.replace(v, **{name: value})
        return v

    def with_mass(self, m: float) -> "Vehicle":
        """The same vehicle with another all-up mass [kg]."""
        if not (m > 0 and math.isfinite(m)):
            raise InputError(f"mass must be a positive number of kg, got {m}")
        return dataclasses.replace(self, airframe=dataclasses.replace(self.airframe, m=m))


def vehicle_from_physical(name: str, motor: MotorParams, propeller: PropellerParams,
                          airframe: Airframe, *, w_max: float, source: str = "",
                          **kwargs) -> Vehicle:
    """Derive kappa_b, kappa_tau, J and c1..c9 (eqs. 5, 7 of morbidi2016)."""
    J = motor.J_m + propeller.J_L
    return Vehicle(
        name=name, airframe=airframe, kappa_b=propeller.kappa_b,
        kappa_tau=propeller.kappa_tau, J=J,
        energy=EnergyCoefficients.from_motor(motor, propeller.kappa_tau, J),
        w_max=w_max, motor=motor, propeller=propeller, source=source, **kwargs)


def vehicle_from_coefficients(name: str, airframe: Airframe, *, kappa_b: float,
                              kappa_tau: float, J: float, c1: float, c2: float, c3: float,
                              c4: float, c5: float, c_accel2: float, w_max: float,
                              **kwargs) -> Vehicle:
    """A vehicle given by its energy coefficients (ganchaudhuri Table I).

    ``c_accel2`` multiplies the squared rotor acceleration (ganchaudhuri's c6, morbidi's
    c7); the terms linear in the acceleration (c6, c8, c9 of morbidi2016) are not given and
    are zero, which is exact for hover-to-hover flights (Remark 2).
    """
    energy = EnergyCoefficients(c1=c1, c2=c2, c3=c3, c4=c4, c5=c5, c6=0.0, c7=c_accel2,
                                c8=0.0, c9=0.0)
    return Vehicle(name=name, airframe=airframe, kappa_b=kappa_b, kappa_tau=kappa_tau, J=J,
                   energy=energy, w_max=w_max, **kwargs)


@dataclass(frozen=True)
class ThrustTorqueBounds:
    """Bounds on thrust [N], torques [N m] and their rates [N/s], [N m/s] (Theorem 1)."""

    T: tuple
    tau_phi: tuple
    tau_theta: tuple
    tau_psi: tuple
    T_dot: tuple
    tau_phi_dot: tuple
    tau_theta_dot: tuple
    tau_psi_dot: tuple


def theorem1_bounds(vehicle: Vehicle, *, w_min: float = 0.0,
                    accel: float | None = None) -> ThrustTorqueBounds:
    """ganchaudhuri Theorem 1 for identical rotors w in [w_min, w_max], a in [-accel, accel].

    Reading: item 4 prints the yaw-torque bounds with the lower rotor speeds on both sides,
    which would pin tau_psi to 0 for w_min = 0; from tau_psi = kappa_tau (w1^2 - w2^2 +
    w3^2 - w4^2) the bounds are +-kappa_tau (2 w_max^2 - 2 w_min^2), used here.
    """
    accel = vehicle.max_rotor_accel if accel is None else accel
    if accel is None:
        raise InputError(f"vehicle '{vehicle.name}' has no rotor-acceleration bound; pass accel")
    kb, kt, d = vehicle.kappa_b, vehicle.kappa_tau, vehicle.airframe.ell
    lo2, hi2, W, A = w_min**2, vehicle.w_max**2, vehicle.w_max, accel
    return ThrustTorqueBounds(
        T=(4 * kb * lo2, 4 * kb * hi2),
        tau_phi=(d * kb * (lo2 - hi2), d * kb * (hi2 - lo2)),
        tau_theta=(d * kb * (lo2 - hi2), d * kb * (hi2 - lo2)),
        tau_psi=(kt * 2 * (lo2 - hi2), kt * 2 * (hi2 - lo2)),
        T_dot=(-2 * kb * 4 * W * A, 2 * kb * 4 * W * A),
        tau_phi_dot=(-2 * d * kb * 2 * W * A, 2 * d * kb * 2 * W * A),
        tau_theta_dot=(-2 * d * kb * 2 * W * A, 2 * d * kb * 2 * W * A),
        tau_psi_dot=(-2 * kt * 4 * W * A, 2 * kt * 4 * W * A),
    )


@dataclass(frozen=True)
class Reference:
    """The maker's published figure for a vehicle (a vehicle file's [reference]), to set
    beside the model's."""

    flight_time_min: float  # quoted flight time [min]
    source: str  # where it is quoted


@dataclass(frozen=True)
class PlanarVehicle(_RotorLimits):
    """Quadrotor on the vertical xz-plane with two rotor pairs, morbidi2021 eqs. (21)-(22).

    ``kappa_b`` is the paper's thrust factor c_f and ``kappa_tau`` its drag factor c_tau
    (the names of the 3D vehicle, so the motor model is shared); ``energy`` holds b1..b9,
    which have the formulas of morbidi2016's c1..c9 (morbidi2021 Sect. V).
    """

    name: str
    m: float  # mass M [kg]
    I: float  # pitch inertia [kg m^2]
    d: float  # distance centre of mass to rotor [m]
    kappa_b: float  # thrust factor c_f [N s^2/rad^2]
    kappa_tau: float  # drag-torque factor c_tau [N m s^2/rad^2]
    beta_x: float  # body-frame drag along x_B [1/s]
    beta_z: float  # body-frame drag along z_B [1/s]
    J: float  # motor + propeller inertia J_m + J_L [kg m^2]
    energy: EnergyCoefficients
    w_max: float  # maximum rotor speed [rad/s]
    motor: MotorParams | None = None
    g: float = G  # gravity [m/s^2]
    max_rotor_accel: float | None = None  # default |rotor acceleration| bound [rad/s^2]
    state_bounds: tuple = ()  # default ((state name, lower, upper), ...) in SI units
    source: str = ""
    radius: float | None = None  # bounding radius about the centre [m] (None: d + propeller)

    model_name = "planar"  # class constant: drake_energy.models.planar
    coefficient_letter = "b"  # the energy coefficients b1..b9 (morbidi2021)
    n_rotors = 2  # class constant: the two rotor pairs of eq. (21)

    @property
    def hover_speed_exact(self) -> float:
        """Rotor speed [rad/s] at which n_rotors c_f w^2 = M g."""
        return math.sqrt(self.m * self.g / (self.n_rotors * self.kappa_b))

    @property
    def hover_speed(self) -> float:
        """Boundary rotor speed at t = 0 [rad/s] (exact hover)."""
        return self.hover_speed_exact

    def with_mass(self, m: float) -> "PlanarVehicle":
        """The same vehicle with another mass [kg]."""
        if not (m > 0 and math.isfinite(m)):
            raise InputError(f"mass must be a positive number of kg, got {m}")
        return dataclasses.replace(self, m=float(m))


@dataclass(frozen=True)
class Disturbance:
    """What the flown vehicle meets that the plan did not know (``drake-energy track``).

    Model error as factors on the planned vehicle's values [-]; wind as a constant vector
    plus seeded band-limited gusts [m/s, world], acting through linear body-frame drag
    ``drag`` [1/s] (None: the plan's drag, or -- when there is wind and the plan has none --
    the vehicle's documented ``reference_drag``); an initial position offset [m].
    """

    wind: tuple = (0.0, 0.0, 0.0)  # constant wind, world frame [m/s]
    gust_sigma: float = 0.0  # standard deviation of the gusts per axis [m/s]
    gust_bandwidth_hz: float = 0.5  # gusts are filtered white noise with this corner [Hz]
    mass_factor: float = 1.0  # flown mass / planned mass [-]
    inertia_factor: float = 1.0  # flown / planned inertia [-]
    thrust_factor: float = 1.0  # flown / planned kappa_b and kappa_tau (propellers) [-]
    resistance_factor: float = 1.0  # flown / planned motor resistance R [-]
    initial_offset: tuple = (0.0, 0.0, 0.0)  # start position error [m]
    drag: tuple | None = None  # drag of the flown vehicle [1/s] (see above)
    seed: int = 0  # seed of the gusts

    def __post_init__(self):
        for name in ("mass_factor", "inertia_factor", "thrust_factor", "resistance_factor"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                what = name.replace("_factor", "")
                raise InputError(f"the {what} error factor (--{what}-error) must be a "
                                 f"positive number, got {value}")
        if not (math.isfinite(self.gust_sigma) and self.gust_sigma >= 0):
            raise InputError(f"gusts (--gusts) must be a standard deviation >= 0 [m/s], got "
                             f"{self.gust_sigma}")
        if not self.gust_bandwidth_hz > 0:
            raise InputError("the gust bandwidth (--gust-bandwidth) must be a positive number "
                             f"of Hz, got {self.gust_bandwidth_hz}")
        for name in ("wind", "initial_offset") + (("drag",) if self.drag is not None else ()):
            value = getattr(self, name)
            if len(value) != 3 or not all(math.isfinite(c) for c in value):
                raise InputError(f"{name} needs three finite numbers, got {value}")
        if self.drag is not None and min(self.drag) < 0:
            raise InputError("drag coefficients (--drag) must be >= 0 [1/s], got "
                             + " ".join(f"{c:g}" for c in self.drag))

    @property
    def windy(self) -> bool:
        return any(self.wind) or self.gust_sigma > 0

    def flown(self, vehicle):
        """The vehicle as flown: the planned one with these errors."""
        if isinstance(vehicle, PlanarVehicle):
            if self.windy or self.drag is not None:
                raise InputError("the planar model has its own drag and no wind input; wind, "
                                 "gusts and --drag are for the 3D quadrotor")
            return self._hovers(dataclasses.replace(vehicle, m=vehicle.m * self.mass_factor,
                                                    I=vehicle.I * self.inertia_factor,
                                                    **self._rotors(vehicle)))
        a = vehicle.airframe
        f = self.inertia_factor
        airframe = dataclasses.replace(a, m=a.m * self.mass_factor, I_x=a.I_x * f,
                                       I_y=a.I_y * f, I_z=a.I_z * f)
        drag = self.drag
        if drag is None:
            drag = vehicle.drag if any(vehicle.drag) or not self.windy else vehicle.reference_drag
        if self.windy and not any(drag):
            raise InputError(f"wind acts through drag, and vehicle '{vehicle.name}' has none "
                             "(no [air] reference_drag in its file): give --drag BX BY BZ")
        check_wind(vehicle, airframe.m, drag, self.wind, self.gust_sigma, self.thrust_factor)
        return self._hovers(dataclasses.replace(vehicle, airframe=airframe, drag=tuple(drag),
                                                wind=tuple(float(c) for c in self.wind),
                                                **self._rotors(vehicle)))

    def _hovers(self, flown):
        """The flown vehicle, refused when it cannot hover (thrust/weight at w_max <= 1)."""
        tw = flown.n_rotors * flown.kappa_b * flown.w_max**2 / (flown.m * flown.g)
        if not tw > 1.0:
            raise InputError(f"the flown vehicle cannot hover: thrust/weight {tw:.2f} at w_max "
                             f"(mass x{self.mass_factor:g}, thrust x{self.thrust_factor:g})")
        return flown

    def _rotors(self, vehicle) -> dict:
        """The flown propellers' factors and motor, and the energy coefficients that follow
        from them (a vehicle given by coefficients keeps its own, and has no resistance to
        change)."""
        kb, kt = vehicle.kappa_b * self.thrust_factor, vehicle.kappa_tau * self.thrust_factor
        energy, motor = vehicle.energy, vehicle.motor
        if motor is not None:  # the energy coefficients follow the motor and the propellers
            motor = dataclasses.replace(motor, R=motor.R * self.resistance_factor)
            energy = dataclasses.replace(EnergyCoefficients.from_motor(motor, kt, vehicle.J),
                                         avionics_power=energy.avionics_power)
        elif self.resistance_factor != 1.0:
            raise InputError(f"vehicle '{vehicle.name}' is given by energy coefficients, "
                             "without a motor resistance to change")
        return dict(kappa_b=kb, kappa_tau=kt, motor=motor, energy=energy)


def check_wind(vehicle, m: float, drag, wind, gust_sigma: float = 0.0,
               thrust_factor: float = 1.0) -> None:
    """Refuse a wind [m/s] no flight can hold against: its drag (the largest coefficient
    [1/s] times the wind and three gust sigmas) [m/s^2] beyond what full thrust gives across
    gravity, sqrt(A^2 - g^2) with A = n kappa_b w_max^2 / m (``m`` [kg] as flown)."""
    speed = math.hypot(*wind) + 3.0 * gust_sigma  # (hypot: no overflow to inf at 1e300)
    push = max(drag) * speed
    A = vehicle.n_rotors * vehicle.kappa_b * thrust_factor * vehicle.w_max**2 / m
    room = math.sqrt(max(A * A - vehicle.g**2, 0.0))
    if push > room:
        gusts = " (with 3 gust sigmas)" if gust_sigma else ""
        raise InputError(
            f"a wind of {speed:.3g} m/s{gusts} pushes the vehicle with up to {push:.3g} m/s^2 "
            f"through its drag {max(drag):g} 1/s; full thrust holds against at most "
            f"{room:.3g} m/s^2 while hovering: no flight can hold its path")


# -- parameters by value: a frozen dataclass <-> plain JSON data (core.registry) ----------

for _cls in (MotorParams, PropellerParams, Airframe, EnergyCoefficients, Battery, Disturbance,
             Reference, ForwardFlight):
    register(_cls)
