"""The stats' plots, read back from their matplotlib artists: the success probability as one bar
per value k / K that K trials allow (p = 0 and p = 1 included), the per-object success rates, the
mesh metrics' axes and the coverage plot's counts; every plot names its gripper."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
import trimesh  # noqa: E402

from graspfactory.dataset import stats  # noqa: E402
from graspfactory.dataset.load import ObjectData  # noqa: E402


def bars(ax) -> dict[float, float]:
    """{bar centre: height} of an Axes' bars (rounded centres)."""
    return {round(r.get_x() + r.get_width() / 2, 6): r.get_height() for r in ax.patches}


@pytest.fixture
def figures(monkeypatch):
    """The figures the plot functions save, kept instead of written."""
    kept = []
    monkeypatch.setattr(stats, "_save", lambda fig, stem: kept.append(fig) or [])
    return kept


def test_one_bar_per_k_over_K_with_its_count():
    # K = 5: p in {0, .2, .4, .6, .8, 1}; none at 0.2, most at 1 (as in the default run)
    p = np.array([0.0] * 3 + [0.4] * 2 + [0.6] + [0.8] * 4 + [1.0] * 7, np.float32)  # stored as float32
    fig, ax = plt.subplots()
    values, counts = stats.success_probability_bars(ax, p, np.full(len(p), 5), threshold=0.5)
    assert values.tolist() == pytest.approx([0, 0.2, 0.4, 0.6, 0.8, 1.0])
    assert counts.tolist() == [3, 0, 2, 1, 4, 7]
    drawn = bars(ax)
    assert drawn == {0.0: 3, 0.2: 0, 0.4: 2, 0.6: 1, 0.8: 4, 1.0: 7}  # p = 0 and p = 1 are bars like the rest
    widths = {round(r.get_width(), 9) for r in ax.patches}
    assert len(widths) == 1 and widths.pop() < 0.2  # bars do not touch: each is one value, not a range
    lo, hi = ax.get_xlim()
    assert lo < -0.05 and hi > 1.05  # the end bars lie inside the axes
    # failures (p < threshold) and successes in two colours, named in the legend
    colour = {round(r.get_x() + r.get_width() / 2, 6): r.get_facecolor() for r in ax.patches}
    assert colour[0.0] == colour[0.4] != colour[0.6] == colour[1.0]
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["failure (p < 0.5)", "success (p \u2265 0.5)"]
    assert [t.get_text() for t in ax.get_xticklabels()] == ["0", "0.2", "0.4", "0.6", "0.8", "1"]
    assert sorted(t.get_text() for t in ax.texts) == sorted(["3", "0", "2", "1", "4", "7"])  # counts on the bars
    plt.close(fig)


def test_bars_follow_the_trials_not_a_fixed_K():
    fig, ax = plt.subplots()
    values, counts = stats.success_probability_bars(ax, [0.0, 0.5, 1.0, 1.0], 2)  # K = 2: three bars
    assert values.tolist() == [0.0, 0.5, 1.0] and counts.tolist() == [1, 1, 2]
    ax.clear()
    # a mix of K: the union of their values; 1/2 and 2/4 are one bar
    values, counts = stats.success_probability_bars(ax, [0.5, 0.5, 0.25, 1.0], [2, 4, 4, 4])
    assert values.tolist() == [0.0, 0.25, 0.5, 0.75, 1.0] and counts.tolist() == [0, 1, 2, 0, 1]
    assert bars(ax) == {0.0: 0, 0.25: 1, 0.5: 2, 0.75: 0, 1.0: 1}
    with pytest.raises(ValueError, match="k / K"):
        stats.success_probability_bars(ax, [0.3], 5)
    with pytest.raises(ValueError, match="at least one trial"):
        stats.success_probability_bars(ax, [0.0], 0)
    ax.clear()
    values, counts = stats.success_probability_bars(ax, [1.0, 1.0, 0.0])  # no trials given: the values seen
    assert values.tolist() == [0.0, 1.0] and counts.tolist() == [1, 2]
    plt.close(fig)


def test_success_rate_figure_names_gripper_K_and_objects(figures):
    rng = np.random.default_rng(0)
    k = rng.integers(0, 6, 60)
    p = k / 5
    stats.plot_success_rates(np.array([1.0, 22 / 24, 0.5]), "franka_panda", None, p, trials=np.full(60, 5),
                             threshold=0.5, object_ids=["a", "b", "c"], successes=[24, 22, 12], evaluated=[24, 24, 24])
    fig = figures.pop()
    assert "franka_panda" in fig.texts[0].get_text()  # the suptitle
    left, right = fig.axes
    at = {round(t.get_position()[1]): t.get_text() for t in left.get_yticklabels()}
    assert at == {2: "a", 1: "b", 0: "c"}  # named, the first object at the top
    assert {t.get_text() for t in left.texts} == {"24/24", "22/24", "12/24"}
    assert sorted(round(r.get_width(), 6) for r in left.patches) == pytest.approx(sorted([1.0, 22 / 24, 0.5]))
    assert "5 trials" in right.get_xlabel() and right.get_ylabel() == "grasps"
    assert bars(right) == {v / 5: int(np.sum(k == v)) for v in range(6)}


def test_many_objects_histogram_gives_rate_one_its_own_bar():
    rates = np.array([1.0] * 60 + [0.96] * 5 + [0.9] * 3 + [0.0] * 2)
    fig, ax = plt.subplots()
    stats.object_success_rate_bars(ax, rates, [f"o{i}" for i in range(len(rates))])  # more than 40: a histogram
    got = {c: h for c, h in bars(ax).items() if h}
    assert got == {1.0: 60, 0.95: 5, 0.9: 3, 0.0: 2}
    plt.close(fig)


def test_mesh_metrics_axes_units_and_no_negative_lengths(figures):
    rng = np.random.default_rng(1)
    ours = {"triangles": rng.integers(100, 20000, 13).astype(float), "vertices": rng.integers(50, 10000, 13).astype(float),
            "edge_length_mean": rng.uniform(0.001, 0.03, 13), "edge_length_std": rng.uniform(0.002, 0.05, 13)}
    other = {m: v[::-1] * 1.5 for m, v in ours.items()}
    stats.plot_mesh_metrics(ours, "graspfactory", None, {"ACRONYM": other}, title="robotiq_2f85: 13 meshes")
    fig = figures.pop()
    assert fig.texts[0].get_text() == "robotiq_2f85: 13 meshes"
    axes = fig.axes
    assert [a.get_xlabel() for a in axes] == ["number of triangles", "number of vertices", "mean edge length (mm)",
                                              "std of edge lengths (mm)"]
    assert [a.get_xscale() for a in axes] == ["log", "log", "linear", "linear"]
    assert [a.get_ylabel() for a in axes] == ["density (per decade)"] * 2 + ["density (1/mm)"] * 2
    for a, m in zip(axes[2:], ("edge_length_mean", "edge_length_std")):
        curve = a.lines[0].get_xdata()
        assert curve.min() >= 0  # a length is not negative
        ticks = a.lines[1].get_xdata()  # one tick per mesh, in mm
        assert np.sort(ticks) == pytest.approx(np.sort(ours[m] * 1e3))
    assert [t.get_text() for t in axes[0].get_legend().get_texts()] == ["graspfactory (n=13)", "ACRONYM (n=13)"]


class FakeDataset:
    """What plot_coverage reads of a Dataset: gripper, len and object()."""

    gripper = "robotiq_2f85"

    def __init__(self):
        box = trimesh.creation.box((0.04, 0.03, 0.02))
        n = 50
        rng = np.random.default_rng(2)
        poses = np.tile(np.eye(4), (n, 1, 1))
        poses[:, :3, 3] = rng.normal(size=(n, 3)) * 0.1
        contacts = rng.normal(size=(n, 2, 3)) * 0.01
        evaluated = np.zeros(n, bool)
        evaluated[:10] = True
        success = evaluated.copy()
        success[:3] = False
        self.obj = ObjectData("boxy", 0, {"split": "train"},
                              {"object_from_gripper": poses, "contact_points": contacts, "evaluated": evaluated,
                               "success": success}, {}, np.asarray(box.vertices), np.asarray(box.faces))

    def __len__(self):
        return 7

    def object(self, oid):
        return self.obj


def test_coverage_counts_and_legend(figures):
    stats.plot_coverage(FakeDataset(), ["boxy"], None)
    fig = figures.pop()
    assert fig.texts[0].get_text().startswith("robotiq_2f85: the grasps around 1 of its 7 objects")
    ax = fig.axes[0]
    assert ax.get_title().startswith("boxy\n7 of 10 simulated held; 40 not simulated")
    assert [t.get_text() for t in fig.legends[0].get_texts()] == [
        "simulated, held (success)", "simulated, failed", "collision-free, not simulated (thinned)"]
    fig.canvas.draw()  # a 3D scatter's offsets are its projection, made when drawn
    points = [len(c.get_offsets()) for c in ax.collections if type(c).__name__ == "Path3DCollection"]
    assert points == [40, 3, 7]  # not simulated, failed, held: a hand origin per grasp


def test_plots_written_and_byte_stable(tmp_path):
    p = np.array([0.0, 0.2, 1.0, 1.0])
    for d in ("a", "b"):
        (tmp_path / d).mkdir()
        out = stats.plot_success_rates(np.array([0.5, 1.0]), "franka_panda", tmp_path / d / "success_rate", p,
                                       trials=5, threshold=0.5, object_ids=["x", "y"], successes=[1, 2], evaluated=[2, 2])
        assert [f.name for f in out] == ["success_rate.png", "success_rate.svg"]
    for f in ("success_rate.png", "success_rate.svg"):
        assert (tmp_path / "a" / f).read_bytes() == (tmp_path / "b" / f).read_bytes()
    png = plt.imread(tmp_path / "a" / "success_rate.png")
    assert png.ndim == 3 and min(png.shape[:2]) > 300


def test_the_density_curve_is_scipys_gaussian_kde():
    """The stats' density curves: a Gaussian KDE with Scott's bandwidth, scipy's own in one
    dimension, on a few samples and on many, spread or tight."""
    from scipy.stats import gaussian_kde

    rng = np.random.default_rng(5)
    for v in (rng.normal(size=3), rng.lognormal(size=200), 1e-4 * rng.normal(size=40) + 2.0):
        grid = np.linspace(v.min() - 1.0, v.max() + 1.0, 301)
        want = gaussian_kde(v)(grid)
        assert np.allclose(stats.gaussian_density(v, grid), want, rtol=1e-9, atol=1e-12 * want.max())
