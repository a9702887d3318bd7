"""The theses' experiments, by concept.

* :mod:`~pa10ctl.experiments.setting`: the thesis setting as data (``setting.toml``: start pose,
  line, sampling, gains, force ramp, each number with its source) and its use on a robot
  (:func:`thesis_start`, :func:`thesis_line`);
* :mod:`~pa10ctl.experiments.scenarios`: experiments A, B, C of the PA10 thesis and the
  cooperative task (:data:`EXPERIMENTS`), :func:`run` and :func:`demo`;
* :mod:`~pa10ctl.experiments.stability`: stability of the cooperative task's robot-human loop
  (:func:`stability_map`) and its figures;
* :mod:`~pa10ctl.experiments.results`: :class:`ExperimentResult` and the writing of results
  (all files of a run or none).
"""

# ruff: noqa: F401  (the imports below are the package's re-exports; ruff cannot read an
# __all__ built from the modules' own lists)
from pa10ctl.experiments import results, scenarios, setting, stability
from pa10ctl.experiments.results import (
    THESIS_FIGURES,
    ExperimentResult,
    summary_json,
    thesis_figures,
    write_result,
    write_stability,
    write_viewer,
)
from pa10ctl.experiments.scenarios import (
    EXPERIMENTS,
    cooperative,
    demo,
    experiment_a,
    experiment_b,
    experiment_c,
    format_summary,
    impedance_ode,
    model_difference,
    run,
)
from pa10ctl.experiments.setting import (
    DEFAULT_DELTA_DEG,
    DEFAULT_MD,
    SETTING,
    SETTING_FILE,
    THESIS_DT,
    THESIS_DURATION,
    THESIS_FORCE_FULL,
    THESIS_FORCE_START,
    THESIS_LINE_DZ,
    THESIS_START_DEG,
    CartesianMotion,
    CartesianRun,
    Cooperative,
    GainRun,
    ImpedanceSetting,
    JointMotion,
    JointRun,
    Runs,
    Setting,
    read_setting,
    shoulder_offset,
    thesis_line,
    thesis_robot,
    thesis_start,
)
from pa10ctl.experiments.stability import (
    DEFAULT_STABILITY_CHECKS,
    AdmittanceLoop,
    StabilityCheck,
    StabilityMap,
    StabilityParameter,
    cartesian_mobility,
    format_stability,
    save_stability_plots,
    simulate_stability_point,
    stability_checks_figure,
    stability_figure,
    stability_map,
)

# the package exports what its modules export: each module's __all__ is the one list of names
__all__: list[str] = []
__all__ += results.__all__
__all__ += scenarios.__all__
__all__ += setting.__all__
__all__ += stability.__all__
