"""The LISA Pathfinder parameter table: LTPDA names, values, units, meaning and source.

Values quoted from LTPDA are facts of its public source (``ltp_parameters.m``,
``utils.const.ltp``, the training pages); the controller and noise parameters
are pyltpda's own (stand-ins and reconstructions), labelled as such.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["LPF_FS", "NOISE_CONFIGURATIONS", "PARAMETERS", "TRUE_VALUES", "ParameterInfo", "defaults"]

#: The DFACS rate (Hz): discrete models, controllers and the unit-variance noise inputs.
LPF_FS = 10.0

_S4 = "LTPDA ltp_parameters.m (DFACS External ICD)"
_S3 = "LTPDA training session 2"
_STAND = "pyltpda stand-in (the flight value is not public)"
_NOISE = "pyltpda noise configuration '2016' (tuned to Armano et al. 2016)"


@dataclass(frozen=True)
class ParameterInfo:
    """One LPF model parameter."""

    name: str
    value: float
    units: str
    meaning: str
    source: str

    def as_tuple(self) -> tuple[float, str, str]:
        return (self.value, self.units, self.meaning)


def _p(name: str, value: float, units: str, meaning: str, source: str) -> ParameterInfo:
    return ParameterInfo(name, float(value), units, meaning, source)


PARAMETERS: dict[str, ParameterInfo] = {p.name: p for p in [
    # -- dynamics (EOM) --
    _p("EOM_TM1_M", 1.96, "kg", "mass of test mass 1", _S4),
    _p("EOM_TM2_M", 1.96, "kg", "mass of test mass 2", _S4),
    _p("EOM_SC_M", 422.7, "kg", "mass of the spacecraft", _S4),
    _p("EOM_TM1_STIFF_XX", 1.935e-6, "s^-2",
       "TM1 stiffness along x per unit mass; positive = destabilising (force +k x on the TM), "
       "i.e. omega_1^2 = -EOM_TM1_STIFF_XX", _S4),
    _p("EOM_TM2_STIFF_XX", 2.0e-6, "s^-2",
       "TM2 stiffness along x per unit mass; positive = destabilising, omega_2^2 = -EOM_TM2_STIFF_XX",
       _S4),
    _p("EOM_TM1_DRAG_XX", 0.0, "s^-1", "TM1 residual gas drag along x (force -m d v)", _S4),
    _p("EOM_TM2_DRAG_XX", 0.0, "s^-1", "TM2 residual gas drag along x", _S4),
    # -- interferometer (IFO) --
    _p("IFO_X12X1", 1e-4, "", "IFO cross-talk x1 -> x12 (S21)", _S4),
    _p("IFO_X1X12", 0.0, "", "IFO cross-talk x12 -> x1 (S12)", _S4),
    _p("IFO_X1X1", 0.0, "", "IFO gain error of x1 (S11 = 1 + IFO_X1X1)", _S4),
    _p("IFO_X12X12", 0.0, "", "IFO gain error of x12 (S22 = 1 + IFO_X12X12)", _S4),
    # -- delays (DELAY) --
    _p("DELAY_X1", 0.3, "s", "readout/processing delay of the x1 channel (IFO -> DELAY_IFO)",
       _S3 + " (ssm default 0.3 s; STOC Ex. 6 name)"),
    _p("DELAY_X12", 0.3, "s", "readout/processing delay of the x12 channel", _S3),
    # -- actuators --
    _p("FEEPS_XX", 1.0, "", "thruster (FEEP) x -> x actuation gain (Gdf)", _S4),
    _p("FEEPS_TAU_X", 0.066762, "s", "thruster actuation delay along x", _S4),
    _p("CAPACT_TM1_XX", 1.0, "", "electrostatic x -> x actuation gain on TM1", _S4),
    _p("CAPACT_TM2_XX", 1.0, "", "electrostatic x -> x actuation gain on TM2 (Gsus)", _S4),
    # -- stand-in controllers (DFACS) --
    _p("DFACS_HDF_GAIN", 18.2, "N m^-1",
       "stand-in drag-free controller Hdf: gain K (Hdf = K (1 + wi/s)(1 + s/wz)^2/(1 + s/wp)^2)",
       _STAND),
    _p("DFACS_HDF_FI", 0.02, "Hz", "stand-in Hdf integrator corner fi (wi = 2 pi fi)", _STAND),
    _p("DFACS_HDF_FZ", 0.0333, "Hz", "stand-in Hdf double zero fz", _STAND),
    _p("DFACS_HDF_FP", 0.3, "Hz", "stand-in Hdf double pole fp", _STAND),
    _p("DFACS_HSUS_GAIN", 9.0e-6, "N m^-1",
       "stand-in suspension controller: Hsus = -K (1 + wi/s)(1 + s/wz)^2/(1 + s/wp)^2 "
       "(restoring: negative)", _STAND),
    _p("DFACS_HSUS_FI", 1e-4, "Hz", "stand-in Hsus integrator corner", _STAND),
    _p("DFACS_HSUS_FZ", 3.3e-4, "Hz", "stand-in Hsus double zero", _STAND),
    _p("DFACS_HSUS_FP", 3e-3, "Hz", "stand-in Hsus double pole", _STAND),
    # -- noise models (DIST_*); values of the '2016' configuration --
    _p("DIST_IFO_READOUT_X1", 34.8e-15, "m Hz^-1/2", "x1 readout noise ASD (white)",
       _NOISE + "; x1 set equal to x12 [I]"),
    _p("DIST_IFO_READOUT_X12", 34.8e-15, "m Hz^-1/2", "x12 readout noise ASD (white)", _NOISE),
    _p("DIST_TM1_X", 3.6078e-15, "m s^-2 Hz^-1/2",
       "TM1 force-noise ASD per unit mass above DIST_TM_FZ", _NOISE),
    _p("DIST_TM2_X", 3.6078e-15, "m s^-2 Hz^-1/2",
       "TM2 force-noise ASD per unit mass above DIST_TM_FZ", _NOISE),
    _p("DIST_TM_FZ", 1.5e-4, "Hz", "corner of the low-frequency 1/f tail of the TM force noise "
       "(ASD ~ level |s + wz| / |s + wp|)", _NOISE),
    _p("DIST_TM_FP", 1e-5, "Hz", "pole ending the 1/f tail at very low frequency", _NOISE),
    _p("DIST_FEEPS_X", 1e-7, "N Hz^-1/2", "thruster force-noise ASD on the spacecraft (white)",
       _NOISE + "; level [R]"),
    _p("DIST_CAPACT_TM1_X", 0.0, "N Hz^-1/2", "TM1 actuation force-noise ASD (not actuated in x)",
       _NOISE),
    _p("DIST_CAPACT_TM2_X", 1.96e-15, "N Hz^-1/2",
       "TM2 actuation force-noise ASD (white; 1 fm s^-2 Hz^-1/2 x EOM_TM2_M)", _NOISE),
]}


def defaults(names: list[str] | tuple[str, ...]) -> dict[str, tuple[float, str, str]]:
    """``{name: (value, units, meaning)}`` for a builder's parameters."""
    return {n: PARAMETERS[n].as_tuple() for n in names}


#: The training's "true" values (LTPDA training session 2, topic 5.3).
TRUE_VALUES: dict[str, float] = {
    "FEEPS_XX": 0.82, "CAPACT_TM2_XX": 1.08, "IFO_X12X1": 4e-4,
    "EOM_TM1_STIFF_XX": 1.3e-6, "EOM_TM2_STIFF_XX": 1.9e-6,
}


def _split(total: float, capact: float) -> float:
    """Per-TM acceleration noise so that the differential plateau is ``total``."""
    return float(((total**2 - capact**2) / 2.0) ** 0.5)


#: Noise configurations (parameter values of the DIST_* blocks).  Reconstructions tuned to the
#: published Delta-g levels; the flight noise models are not public.
NOISE_CONFIGURATIONS: dict[str, dict[str, float]] = {
    # Armano et al., PRL 116, 231101 (2016): 5.2 fm s^-2 Hz^-1/2 over 0.7-20 mHz, readout floor
    # 34.8 fm Hz^-1/2 above 60 mHz, a tail below 12 fm s^-2 Hz^-1/2 down to 0.1 mHz.
    "2016": {"DIST_IFO_READOUT_X1": 34.8e-15, "DIST_IFO_READOUT_X12": 34.8e-15,
             "DIST_TM1_X": _split(5.2e-15, 1.0e-15), "DIST_TM2_X": _split(5.2e-15, 1.0e-15),
             "DIST_TM_FZ": 1.5e-4, "DIST_TM_FP": 1e-5, "DIST_FEEPS_X": 1e-7,
             "DIST_CAPACT_TM1_X": 0.0, "DIST_CAPACT_TM2_X": 1.0e-15 * 1.96},
    # Armano et al., PRL 120, 061101 (2018) [R]: 1.74 fm s^-2 Hz^-1/2 above 2 mHz; the sub-mHz tail
    # follows the 2024 whole-mission fit 1.1 fm s^-2 Hz^-1/2 x (1 mHz / f) (Armano et al., arXiv:2405.05207).
    "2018": {"DIST_IFO_READOUT_X1": 34.8e-15, "DIST_IFO_READOUT_X12": 34.8e-15,
             "DIST_TM1_X": _split(1.74e-15, 0.5e-15), "DIST_TM2_X": _split(1.74e-15, 0.5e-15),
             "DIST_TM_FZ": 1.1e-3 / 1.74, "DIST_TM_FP": 5e-6, "DIST_FEEPS_X": 1e-7,
             "DIST_CAPACT_TM1_X": 0.0, "DIST_CAPACT_TM2_X": 0.5e-15 * 1.96},
}
