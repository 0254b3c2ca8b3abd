"""The average of consecutive checkpoints (rl.runs.average) and averaged candidates in a selection
(rl.evaluation.selection, TrainConfig.select_average)."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch
from rsl_rl.modules.normalization import EmpiricalNormalization

from gaitref.errors import ConfigError, GaitrefError
from rl.config import EnvConfig, TrainConfig
from rl.evaluation import selection as S
from rl.runs import average as A
from rl.runs.folder import load_checkpoint, read_checkpoint

N_IN = 5


class Net(torch.nn.Module):
    """rsl-rl's layout of a network's state dict: ``obs_normalizer.*`` then ``mlp.<k>.*``."""

    def __init__(self, hidden: tuple[int, ...] = (8,), seed: int = 0, mean: float = 0.0, std: float = 1.0) -> None:
        super().__init__()
        torch.manual_seed(seed)
        self.obs_normalizer = EmpiricalNormalization(N_IN)
        self.obs_normalizer._mean[:] = mean + torch.randn(1, N_IN)
        self.obs_normalizer._std[:] = std * (0.5 + torch.rand(1, N_IN))
        self.obs_normalizer._var[:] = self.obs_normalizer._std.square()
        self.obs_normalizer.count.fill_(1000 + seed)
        layers, n = [], N_IN
        for h in hidden:
            layers += [torch.nn.Linear(n, h), torch.nn.ELU()]
            n = h
        layers.append(torch.nn.Linear(n, 2))
        self.mlp = torch.nn.Sequential(*layers)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.mlp(self.obs_normalizer(x))


def net_from(state: dict, hidden: tuple[int, ...] = (8,)) -> Net:
    net = Net(hidden)
    net.load_state_dict(state)
    return net


def checkpoint(path: Path, it: int, seed: int, hidden: tuple[int, ...] = (8,)) -> Path:
    actor, critic = Net(hidden, seed=seed), Net(hidden, seed=100 + seed)
    torch.save({"actor_state_dict": actor.state_dict(), "critic_state_dict": critic.state_dict(),
                "optimizer_state_dict": {"seed": seed}, "iter": it}, path)
    return path


def test_a_network_put_on_another_normalizer_maps_every_input_alike():
    net, other = Net(seed=1), Net(seed=2, mean=3.0, std=2.0)
    moved = A.onto_normalizer(net.state_dict(), other.obs_normalizer._mean, other.obs_normalizer._std)
    x = torch.randn(64, N_IN) * 3
    again = net_from(moved)
    assert torch.equal(again.obs_normalizer._mean, other.obs_normalizer._mean)  # the new normaliser's buffers
    assert torch.allclose(again(x), net(x), atol=1e-5)
    assert not torch.allclose(net_from({**net.state_dict(), **{k: v for k, v in moved.items() if "obs" in k}})(x),
                              net(x), atol=1e-3)  # the buffers alone would change it: the first layer takes it up
    bare = {"mlp.0.weight": torch.ones(2, 2)}
    assert A.onto_normalizer(bare, torch.zeros(2), torch.ones(2)) == bare


def test_an_average_of_linear_networks_is_their_mean_output_and_keeps_the_newest_normalizer():
    nets = [Net((), seed=s, mean=s, std=1 + s) for s in range(3)]  # one linear layer: the average is exact
    avg = net_from(A.average_states([n.state_dict() for n in nets]), ())
    x = torch.randn(32, N_IN)
    assert torch.allclose(avg(x), torch.stack([n(x) for n in nets]).mean(0), atol=1e-5)
    assert torch.equal(avg.obs_normalizer._std, nets[-1].obs_normalizer._std)
    assert int(avg.obs_normalizer.count) == int(nets[-1].obs_normalizer.count)
    one = net_from(A.average_states([nets[1].state_dict()]), ())
    assert torch.allclose(one(x), nets[1](x), atol=1e-6)  # the average of one checkpoint is that checkpoint
    with pytest.raises(GaitrefError, match="nothing to average"):
        A.average_states([])
    with pytest.raises(GaitrefError, match="shape of mlp.0.weight"):
        A.average_states([Net((8,)).state_dict(), Net((4,)).state_dict()])


def test_averaged_checkpoints_load_as_the_newest_with_the_mean_of_the_networks(tmp_path):
    paths = [checkpoint(tmp_path / f"model_{it}.pt", it, seed) for seed, it in enumerate((100, 150, 200))]
    out = A.average_checkpoints(paths, tmp_path / A.average_name(100, 200))
    assert out.name == "average_100-200.pt" and not list(tmp_path.glob("*.tmp*"))
    d = read_checkpoint(out)  # weights_only, the layout of a checkpoint
    assert d["iter"] == 200 and d["averaged_iterations"] == [100, 150, 200] and d["optimizer_state_dict"]["seed"] == 2
    last = torch.load(paths[-1], weights_only=True)
    for net in A.NETWORKS:
        assert torch.equal(d[net]["obs_normalizer._mean"], last[net]["obs_normalizer._mean"])
        folded = [A.onto_normalizer(torch.load(p, weights_only=True)[net], last[net]["obs_normalizer._mean"],
                                    last[net]["obs_normalizer._std"]) for p in paths]
        for k in ("mlp.0.weight", "mlp.2.bias"):
            assert torch.allclose(d[net][k], torch.stack([f[k] for f in folded]).mean(0), atol=1e-6)

    class Alg:  # what load_checkpoint hands the state to (rsl-rl's PPO.load)
        def load(self, state, cfg, strict):
            self.state = state

    alg = Alg()
    assert load_checkpoint(out, alg, 200) == 200 and alg.state["averaged_iterations"] == [100, 150, 200]
    with pytest.raises(GaitrefError, match="same networks"):
        bad = tmp_path / "model_250.pt"
        torch.save({"actor_state_dict": {"x": torch.ones(1)}, "critic_state_dict": {},
                    "optimizer_state_dict": {}, "iter": 250}, bad)
        A.average_checkpoints([paths[0], bad], tmp_path / "average_100-250.pt")
    assert not (tmp_path / "average_100-250.pt").exists()  # nothing half-written


def test_windows_are_every_run_of_k_consecutive_checkpoints():
    found = [(it, Path(f"model_{it}.pt")) for it in (300, 350, 400, 450)]
    assert [[it for it, _ in w] for w in S.average_windows(found, 3)] == [[300, 350, 400], [350, 400, 450]]
    assert S.average_windows(found, 1) == [] and S.average_windows(found, 5) == []


def test_averages_compete_with_the_checkpoints_and_win_only_by_the_rank(monkeypatch, tmp_path):
    import rl.evaluation.policy as P
    import rl.runs.folder as F

    # candidate file: starts (falls, tracking error); the schedule tracks alike, no fall
    table = {"model_0.pt": (0, 0.0), "model_300.pt": (2, 0.3), "model_400.pt": (1, 0.2), "model_500.pt": (1, 0.1),
             "model_600.pt": (3, 0.1), "average_300-500.pt": (0, 0.4), "average_400-600.pt": (0, 0.5)}
    found = [(it, tmp_path / f"model_{it}.pt") for it in (600, 500, 400, 300, 0)]
    monkeypatch.setattr(F, "checkpoints", lambda run: found)
    monkeypatch.setattr(P, "evaluate_box", lambda robot, lib, run, envs, checkpoint: (report(), None))
    written = []

    def fake_average(paths, out):
        written.append(([p.name for p in paths], out))
        return out

    monkeypatch.setattr(A, "average_checkpoints", fake_average)

    def starts(robot, lib, run, probe):
        def result(path):
            falls, error = table[path.name]
            return S.StartsResult(falls=falls, starts=800, tracking_error=error)

        return result

    monkeypatch.setattr(S, "_starts_evaluator", starts)
    plain = S.select_checkpoint(None, None, tmp_path, mode="box")
    assert plain.path.name == "model_500.pt" and plain.averaged == () and not written
    sel = S.select_checkpoint(None, None, tmp_path, mode="box", average=3)
    assert written == [(["model_300.pt", "model_400.pt", "model_500.pt"], tmp_path / "checkpoints" /
                        "average_300-500.pt"),
                       (["model_400.pt", "model_500.pt", "model_600.pt"], tmp_path / "checkpoints" /
                        "average_400-600.pt")]
    # both averages are fall-free where every checkpoint fell: the better-tracking one, 300-500
    assert sel.path.name == "average_300-500.pt" and sel.iteration == 500 and sel.averaged == (300, 400, 500)
    d = sel.to_dict()
    assert d["checkpoint"] == "average_300-500.pt" and d["averaged"] == [300, 400, 500]
    assert [c["checkpoint"] for c in d["candidates"]][-2:] == ["average_300-500.pt", "average_400-600.pt"]
    assert sel.candidates[-2].name == "average of 300-500 (3 checkpoints)"
    assert sel.candidates[-2].line().startswith("average of 300-500 (3 checkpoints): score")
    # an exact tie goes to the single checkpoint
    tie = [S.CandidateScore(500, 0.0, (0.0, 0.0, 0.0), 0, checkpoint="average_400-500.pt", averaged=(400, 500)),
           S.CandidateScore(500, 0.0, (0.0, 0.0, 0.0), 0, checkpoint="model_500.pt")]
    assert min(tie, key=S.rank_key).checkpoint == "model_500.pt"


def report(vx: float = 0.02, wz: float = 0.05):
    from rl.evaluation.box import ScheduleReport

    return ScheduleReport(envs=16, seconds=60.0, falls=0, segments=[], mean_abs_error=[vx, 0.01, wz],
                          step_frequency_hz=3.3, reference_step_frequency_hz=3.33, swing_clearance_m=0.03,
                          reference_swing_height_m=0.04, tracks=True)


def test_select_average_needs_a_selection_and_a_sane_count():
    box = EnvConfig(commands=((0.0, 0.4), (0.0, 0.0), (0.0, 0.0)))
    assert TrainConfig(env=box, select="box", select_average=5).select_average == 5
    for kw, match in (({"select_average": 3}, "needs --select"),
                      ({"select": "box", "select_average": 0}, "select-average"),
                      ({"select": "box", "select_average": 51}, "select-average"),
                      ({"select": "box", "select_average": 2.5}, "whole number")):
        with pytest.raises(ConfigError, match=match):
            TrainConfig(env=box, **kw)
    d = TrainConfig(env=box, select="gains", select_average=4).to_dict()
    assert TrainConfig.from_dict(d).select_average == 4
