"""RunnerProfile: everything the avatar runtime needs to run like one runner."""
from __future__ import annotations

from dataclasses import dataclass, field

from gaitfit.model.laws import BodySize, GaitLaws
from gaitfit.model.motion import JointProfiles, SpeedSlope, default_profile
from gaitfit.model.planted_default import planted_default
from gaitfit.model.skeleton import Skeleton, skeleton_from_height

DEFAULT_HEIGHT_M = 1.75  # height of the paper's default runner when no profile is given


@dataclass(frozen=True)
class RunnerProfile:
    """Laws (eq 1-4), skeleton, joint-angle/pelvis profiles, and optional fit information.

    fit:        fit quality and uncertainty (ci95 per coefficient, marker RMSE, ...), free-form
    provenance: input files with hashes, gaitfit version, settings, free-form
    speed_slope: the profiles' change per m/s about a reference speed (a fit over several speeds),
                 or None: `profile` at every speed
    """

    laws: GaitLaws
    skeleton: Skeleton
    profile: JointProfiles
    name: str = "runner"
    fit: dict = field(default_factory=dict)
    provenance: dict = field(default_factory=dict)
    speed_slope: SpeedSlope | None = None

    @property
    def body(self) -> BodySize:
        return BodySize(self.skeleton.leg_length_m, self.skeleton.height_m)


def paper_default_profile(height_m: float = DEFAULT_HEIGHT_M, *, planted: bool = True) -> RunnerProfile:
    """The paper's runner: its coefficients and proportions, and a joint profile whose stance foot stays
    on the belt (gaitfit.model.planted_default: leg joints and pelvis with a speed slope, beyond Table 1 where
    planting needs it; the trunk and arms gaitfit's default). planted=False: gaitfit's default joint
    profile inside Table 1 (gaitfit.model.motion.default_profile), whose replayed stance foot slides ~19 cm
    per stance at 3 m/s."""
    skeleton = skeleton_from_height(height_m)
    if not planted:
        return RunnerProfile(GaitLaws(), skeleton, default_profile(skeleton), name="paper default (Table 1)")
    profile, slope = planted_default(skeleton)
    return RunnerProfile(GaitLaws(), skeleton, profile, name="paper default", speed_slope=slope)
