"""The structured config schema (dataclasses): the env's and the scenarios' (what ``gim.envs`` needs), the
learners', phase 1's and phase 2's; :mod:`gim.config` stores them under :class:`gim.config.GimConfig` and
composes them.  The ground floor: it imports nothing of the project.  Every choice DESIGN.md fixes is a field
here with DESIGN.md's default; the YAML under ``conf/`` selects groups and may override values.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

from omegaconf import II, MISSING


# -- the env and the scenarios ----------------------------------------------------
class CameraBackend(str, Enum):
    raycast = "raycast"
    tiny = "tiny"


class ObsFormat(str, Enum):
    compact = "compact"
    image = "image"


@dataclass
class SimConfig:
    control_period: float = 0.1  # s of simulated time per env step (paper-consistent)
    substeps: int = 4  # physics steps per control period (1/40 s each)
    episode_steps: int = 150  # the paper's time-bounded episode


@dataclass
class RobotConfig:
    f_max: float = 10.0  # motor force limit of each wheel (N m)
    wheel_speed_max: float = 10.0  # rad/s at full force (about 0.98 m/s)


@dataclass
class SensorConfig:
    range: float = 1.0  # m
    height: float = 0.15  # m above the floor


@dataclass
class CameraConfig:
    backend: CameraBackend = CameraBackend.raycast
    format: ObsFormat = ObsFormat.compact
    size: int = 64
    fov_deg: float = 60.0
    height: float = 0.3  # m above the floor
    max_depth: float = 8.5  # m, the arena's diagonal


@dataclass
class ArenaConfig:
    size: float = 6.0  # m, walled square
    object_height: float = 0.5  # every wall, obstacle and scenario object
    object_half_size: float = 0.15  # scenario objects are 0.3 m pillars


@dataclass
class NonStationaryConfig:
    every_episodes: int = 100
    fraction: float = 0.25


@dataclass
class ScenarioConfig:
    """Base of every scenario's parameters; ``name`` is the group option."""

    name: str = MISSING
    target: str = ""  # the Scenario subclass, "module:Class" (the registry: conf/scenario/*.yaml)
    tlo_objective: int = 0  # TLO: index of the thresholded (primary) objective
    tlo_thresholds: list[float] = field(default_factory=list)  # TLO: the threshold grid (episode return)
    hv_reference: list[float] = field(default_factory=list)  # hypervolume reference point (per objective)


@dataclass
class EnvConfig:
    """Everything an env needs besides the scenario; ``gim.envs`` uses it standalone."""

    sim: SimConfig = field(default_factory=SimConfig)
    robot: RobotConfig = field(default_factory=RobotConfig)
    sensors: SensorConfig = field(default_factory=SensorConfig)
    camera: CameraConfig = field(default_factory=CameraConfig)
    arena: ArenaConfig = field(default_factory=ArenaConfig)
    nonstationary: NonStationaryConfig = field(default_factory=NonStationaryConfig)


# -- the learners and the phases ---------------------------------------------------
class Device(str, Enum):
    auto = "auto"  # CUDA when torch sees a GPU, else the CPU
    cpu = "cpu"
    cuda = "cuda"


@dataclass
class ComputeConfig:
    """Where and how learning runs; every learner, the skill library's actors and the replay buffers follow it."""

    device: Device = Device.auto
    flush_denormal: bool = True  # subnormal floats flushed to 0 (about 11 % of a trained model's state was subnormal)
    # gim.ddpg.LeanUpdate (bit-identical to SB3's update at pre_tanh_penalty 0); false: SB3's own train() (DDPG's
    # loss only: phase 1 then needs skill_learning.ddpg.pre_tanh_penalty=0)
    lean_update: bool = True


@dataclass
class BudgetConfig:
    name: str = "smoke"
    bench_steps: int = 2000  # env steps per benchmark measurement
    seeds: int = 2  # runs per method, scenario and group in `gim reproduce` (seeds 0 .. n-1)
    # every DDPG's hidden layers (phase 1's skills, phase 2's learners, HDDPG): the original DDPG's 400-300 at every
    # budget but smoke, whose 64-64 keeps the tests fast (nothing quoted comes from smoke)
    net_arch: list[int] = field(default_factory=lambda: [400, 300])


@dataclass
class DDPGConfig:
    """Stable-Baselines3 DDPG; the actor-critic of the original DDPG (400-300 hidden units; 64-64 at the tests'
    ``smoke`` budget, ``budget.net_arch``)."""

    net_arch: list[int] = II("budget.net_arch")  # the budget's (400-300 but at smoke); a method may override it
    learning_rate: float = 1e-3
    buffer_size: int = 50_000
    learning_starts: int = 300
    batch_size: int = 64
    tau: float = 0.005
    gamma: float = 0.99
    train_freq: int = 1
    gradient_steps: int = 1
    ou_sigma: float = 0.2  # Ornstein-Uhlenbeck exploration noise
    ou_theta: float = 0.15
    ou_dt: float = 1.0  # the OU process's time step: one per control step, as in phase 2 (SB3's default is 1e-2)
    fused_adam: bool = True  # torch's fused Adam (the same algorithm in one kernel; rounding may differ)
    pre_tanh_penalty: float = 0.0  # the actor's loss + this * mean(pre-tanh output ** 2); 0: DDPG's loss


@dataclass
class SkillsConfig:
    """Phase 1's learning cycle (paper: 100 cycles x 2500 episodes x 150 steps)."""

    cycles: int = 100
    episodes_per_cycle: int = 2500
    eval_episodes: int = 3  # per skill, after every cycle
    last_cycles: int = 10  # success ratio averaged over the last cycles
    tau: float = 0.3  # m, bounce back's distance and the facing-obstacle start
    # the project's: a bound on the actors' pre-tanh output (DDPG's actor stalled in a corner of the action box,
    # mean |pre-tanh| 11-34, standing still or spinning; docs/results.md, "Phase 1"); both samplers alike
    ddpg: DDPGConfig = field(default_factory=lambda: DDPGConfig(pre_tanh_penalty=0.01))


@dataclass
class SamplerConfig:
    name: str = MISSING


@dataclass
class RandomSamplerConfig(SamplerConfig):
    name: str = "random"


@dataclass
class CompetenceProgressConfig:
    """GIME's machinery (predictor + Q-learner on its learning progress), shared by the preference explorer
    (``gim.skills.samplers.GimeParams``)."""

    lr: float = 0.085  # the paper's alpha
    dropout: float = 0.35
    epochs: int = 5  # predictor updates per cycle
    bins: int = 10  # discretisation of rho_t
    q_alpha: float = 0.3
    q_gamma: float = 0.5
    epsilon: float = 0.1
    q_init: float = 0.5


@dataclass
class GimeSamplerConfig(CompetenceProgressConfig, SamplerConfig):
    """GIME: the paper's predictor table, plus the Q-learner's (project) settings."""

    name: str = "gime"


PAPER_TEST_PREFERENCES = [
    [0.66, 0.34],
    [0.33, 0.67],
    [0.28, 0.72],
    [0.54, 0.46],
    [0.68, 0.32],
    [0.44, 0.56],
    [0.88, 0.12],
    [0.65, 0.35],
    [0.48, 0.52],
    [0.71, 0.29],
]  # the paper's table of uniformly sampled user preferences, in order


@dataclass
class ProtocolConfig:
    """Phase 2's protocol (paper: 2500 training episodes, then 10 preferences x 250 test episodes)."""

    train_episodes: int = 2500
    test_episodes: int = 250  # per test preference
    episodes_per_preference: int = 25  # a training block: one preference (OLS: weight, TLO: threshold)
    # OLS and TLO: the deterministic episodes at the end of each training block that measure a policy's value
    # vector; part of the block (every method plays the same episodes); 0: the block's learning episodes' mean
    eval_episodes: int = 5
    # the non-stationary group moves objects every this many training blocks (paper: 100 episodes / 25 per
    # block = 4); conf/config.yaml sets env.nonstationary.every_episodes from it
    blocks_between_moves: int = 4
    # every learner keeps its replay buffer across preference blocks, rewards relabelled with the preference
    # served now (project choice, gim/morl/replay.py); false: empty at every block (Algorithm 2)
    relabel_replay: bool = True
    # testing: the policy serving a test preference goes on learning online with exploration noise, for every
    # method (project reading of the paper's online adaptation); false: served deterministically, no learning
    test_learning: bool = True
    # the preference explorer's candidates w1 in {0, step, ..., 1}; the training phase must have at least twice
    # as many blocks as candidates, so that the explorer chooses rather than tries each once
    preference_step: float = 0.1
    test_preferences: list[list[float]] = field(default_factory=lambda: [list(p) for p in PAPER_TEST_PREFERENCES])


@dataclass
class ExplorerConfig(CompetenceProgressConfig):
    """The IM preference explorer: GIME's predictor and Q-learner over preferences (candidates:
    ``protocol.preference_step``)."""


class MethodRole(str, Enum):
    paper = "paper"  # a method of the paper's comparison
    floor = "floor"  # learns nothing: what a method must beat to count as having learned
    extension = "extension"  # the project's own, beyond the paper: compared with GIM-MORL in a family of its own
    ceiling = "ceiling"  # a scripted planner that knows the objects: what the normalised score divides by
    reference = "reference"  # another MORL method beside the paper's comparison (CAPQL): a family of its own


@dataclass
class MethodConfig:
    """Every method's node; ``conf/method/<name>.yaml`` is the registry entry (see gim.morl.methods)."""

    name: str = MISSING
    label: str = MISSING  # how the report names it
    role: MethodRole = MethodRole.paper
    target: str = MISSING  # the Method subclass, "module:Class"


@dataclass
class RFPBMethodConfig(MethodConfig):
    """IM-MORL and GIM-MORL: explorer + RFPB + (H)DDPG."""

    kappa: float = 1.0  # robustness beta = mean - kappa * std
    window: int = 20  # W, the returns window of beta
    explorer: ExplorerConfig = field(default_factory=ExplorerConfig)
    # every phase-2 learner's buffer holds a whole default-budget run (at most 340 x 150 = 51,000 control steps),
    # so no method forgets earlier experience than another (OLS, TLO: the same default below)
    ddpg: DDPGConfig = field(default_factory=lambda: DDPGConfig(learning_starts=100, buffer_size=60_000, ou_dt=1.0))


class AtomicActing(str, Enum):
    actor = "actor"  # the actor's output plus OU noise (the paper's DDPG)
    # the critic's best of the actor's action and the grid {-1, 0, 1}^4, plus the same OU noise
    # (gim.morl.critic_acting: the counterpart of GIM-MORL's method.acting=critic for the atomic learners)
    critic = "critic"


@dataclass
class IMMORLConfig(RFPBMethodConfig):
    name: str = "im_morl"
    acting: AtomicActing = AtomicActing.actor  # how the DDPG chooses its wheel controls, in training and testing


class HDDPGCritic(str, Enum):
    continuous = "continuous"  # Q(s, a) of the actor's continuous output (Algorithm 2)
    skills = "skills"  # Q(s, .) over the skills, max over skills in the TD target (the paper's TD error)


class HDDPGActing(str, Enum):
    actor = "actor"  # the actor's output plus OU noise, decoded (Algorithm 2)
    critic = "critic"  # the centre of the critic's best skill plus OU noise, decoded (needs critic=skills)


class SkillOrder(str, Enum):
    paper = "paper"  # the skill line in the paper's table order
    behaviour = "behaviour"  # neighbours behave alike, idle skills dropped (gim.skills.check.behaviour_order)


@dataclass
class GIMMORLConfig(RFPBMethodConfig):
    name: str = "gim_morl"
    skill_steps: int = 5  # control steps per chosen skill
    # the order of the skills along HDDPG's one continuous action (the project's choice, measured: docs/results.md;
    # the paper is silent)
    skill_order: SkillOrder = SkillOrder.behaviour
    # HDDPG's OU noise: its stationary standard deviation in intervals of the skill line (one is 2 / n wide)
    noise_bins: float = 0.5
    # HDDPG's critic: Q(s, a) of the continuous skill value (Algorithm 2's target), or Q(s, .) over the skills
    # with the max over skills in the target (the paper's TD error, eq. delta; gim.morl.hddpg.SkillCriticHDDPG).
    # The project's default is `skills`: the continuous critic saturated the actor (docs/results.md)
    critic: HDDPGCritic = HDDPGCritic.skills
    # how HDDPG chooses a skill, in training and testing: its actor's output (Algorithm 2), or the critic's best
    # skill, the argmax of the max in the critic's TD target (critic=skills only; gim.morl.hddpg.SkillCriticHDDPG).
    # Both add the same OU noise.  The project's default is `critic`: the actor followed its critic in about a
    # third of the states or fewer, and on SAR it kept entering fire (docs/results.md)
    acting: HDDPGActing = HDDPGActing.critic


class DriftDetector(str, Enum):
    none = "none"  # the paper's GIM-MORL
    adwin = "adwin"  # river.drift.ADWIN
    page_hinkley = "page_hinkley"  # river.drift.PageHinkley


class DriftStreams(str, Enum):
    both = "both"
    observations = "observations"  # per-episode observation summaries only
    returns = "returns"  # the served policy's scalarised returns per preference region only


class DriftReturnScale(str, Enum):
    range = "range"  # a return scaled by the running range of every return seen
    preference = "preference"  # standardised against the earlier returns at the same preference (gim.morl.drift)


@dataclass
class DriftConfig:
    """The drift detector of drift-aware GIM-MORL (``gim.morl.drift``), one per stream."""

    detector: DriftDetector = DriftDetector.adwin
    streams: DriftStreams = DriftStreams.both
    return_scale: DriftReturnScale = DriftReturnScale.range  # how a return is brought into [0, 1]
    # ADWIN's confidence (river's default 0.002 found a 6-sd drop of a unit-range stream after a median 64 episodes
    # and missed 16 of 50; 0.05: a median 34, at most 69, 1 missed, and no false alarm in 20,000 steady episodes)
    adwin_delta: float = 0.05
    adwin_clock: int = 1  # ADWIN checks for a cut after every episode
    min_window: int = 5  # ADWIN: the shortest sub-window either side of a cut
    grace_period: int = 10  # episodes a stream is watched before its first alarm (PH: min_instances)
    ph_delta: float = 0.005  # Page-Hinkley's tolerated drift of the mean
    ph_threshold: float = 8.0  # Page-Hinkley's alarm threshold (streams are in [0, 1]; 8: 0.07 false alarms / 100)
    recheck: int = 3  # post-alarm returns after which a stored policy that lost robustness is dropped
    # the observation features watched (gim.morl.drift.EpisodeSummary's names); empty: all of them
    features: list[str] = field(default_factory=list)


@dataclass
class GIMMORLDriftConfig(GIMMORLConfig):
    """GIM-MORL that notices when the world changes (the paper's future work; the project's extension)."""

    name: str = "gim_morl_drift"
    drift: DriftConfig = field(default_factory=DriftConfig)


@dataclass
class LifelongConfig:
    """``gim lifelong run``: one robot in one world; the scenario's objects appear, a drift alarm starts phase 2."""

    appear_episode: int = 60  # the robot's episode (practice and evaluation alike) at which the objects appear
    max_episodes: int = 400  # phase 1 stops here if no alarm came (phase 2 then never starts)
    method: str = "gim_morl"  # phase 2's method, with the skill library learned so far
    # objects appearing show as objects in view (0 in the static arena): Page-Hinkley finds that step within a few
    # episodes, where ADWIN needs tens (measured: README)
    drift: DriftConfig = field(
        default_factory=lambda: DriftConfig(
            detector=DriftDetector.page_hinkley,
            streams=DriftStreams.observations,
            ph_threshold=3.0,
            features=["objects_in_view"],
        )
    )


@dataclass
class OLSConfig(MethodConfig):
    """Optimistic linear support with a DDPG per corner weight."""

    name: str = "ols"
    epsilon: float = 1e-3  # the corner search ends when no corner weight can improve more (then: reuse)
    acting: AtomicActing = AtomicActing.actor  # as IM-MORL's
    ddpg: DDPGConfig = field(default_factory=lambda: DDPGConfig(learning_starts=100, buffer_size=60_000, ou_dt=1.0))


@dataclass
class TLOConfig(MethodConfig):
    """Thresholded lexicographic ordering with a vector-critic DDPG, one policy per threshold."""

    name: str = "tlo"
    c: float = 0.01  # actor objective min(Q_primary, tau) + c * Q_secondary
    acting: AtomicActing = AtomicActing.actor  # as IM-MORL's (by the critic: the candidates' actor objective)
    ddpg: DDPGConfig = field(default_factory=lambda: DDPGConfig(learning_starts=100, buffer_size=60_000, ou_dt=1.0))


@dataclass
class RandomSkillsConfig(MethodConfig):
    """A floor (not the paper's): uniformly random skill choices, no learning."""

    name: str = "random_skills"
    skill_steps: int = 5
    # the skills it draws from: GIM-MORL's default skill line (behaviour: idle skills dropped), so the floor picks
    # among the skills GIM-MORL may pick
    skill_order: SkillOrder = SkillOrder.behaviour


@dataclass
class CAPQLConfig(MethodConfig):
    """CAPQL (MORL-Baselines' defaults) under the protocol's rules (every learner's): a reference method."""

    name: str = "capql"
    learning_rate: float = 3e-4
    gamma: float = 0.99
    tau: float = 0.005
    net_arch: list[int] = field(default_factory=lambda: [256, 256])  # CAPQL's own at every budget, smoke too
    num_q_nets: int = 2
    alpha: float = 0.2  # the entropy coefficient
    weight_angle_deg: float = 22.5  # CAPQL.train's weight sampler: weights within this angle of the equal one
    # the protocol's rules (DDPGConfig's): one gradient step per control step from the 100th, batches of 64
    gradient_updates: int = 1
    learning_starts: int = 100
    batch_size: int = 64
    buffer_size: int = 60_000


def method_schemas() -> dict[str, type[MethodConfig]]:
    """Each method's schema by the method's name: every :class:`MethodConfig` subclass that names one
    (``conf/method/<name>.yaml`` selects it as ``<name>_schema``)."""
    out: dict[str, type[MethodConfig]] = {}
    todo = list(MethodConfig.__subclasses__())
    while todo:
        cls = todo.pop()
        todo.extend(cls.__subclasses__())
        name = cls.__dataclass_fields__["name"].default
        if isinstance(name, str) and name != MISSING:
            out[name] = cls
    return dict(sorted(out.items()))
