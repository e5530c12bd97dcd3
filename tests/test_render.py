"""Video and stills replayed from a run's log (MuJoCo offscreen, EGL; imageio-ffmpeg)."""
import pytest

from multicontact import render

try:
    render.check_available()
    _WHY = None
except render.RenderUnavailable as e:
    _WHY = str(e)

needs_render = pytest.mark.skipif(_WHY is not None, reason=f"no offscreen rendering here: {_WHY}")


@needs_render
def test_render_cli_writes_an_mp4_of_duration_x_fps_frames(tmp_path):
    import imageio.v2 as imageio
    from test_cli import _cli
    out = tmp_path / "v.mp4"
    r = _cli("render", "paper_4_2_static", "--duration", "0.3", "--fps", "20", "-o", str(out), "--quiet")
    assert r.returncode == 0, r.stderr
    rd = imageio.get_reader(str(out), format="FFMPEG")
    try:
        assert rd.count_frames() == 6  # 0.3 s x 20 fps
        frame = rd.get_data(0)
        assert frame.shape[2] == 3 and frame.shape[:2] == (render.VIDEO_SIZE[1], render.VIDEO_SIZE[0])
        assert frame.std() > 10  # a picture, not a blank frame
    finally:
        rd.close()


@needs_render
def test_run_with_video_writes_the_runs_mp4_beside_its_log(tmp_path):
    """`run --video`: video.mp4 of that run (FPS frames per simulated second) next to log.npz, named in the output."""
    import imageio.v2 as imageio
    import numpy as np
    from test_cli import _cli
    r = _cli("run", "paper_4_2_static", "--duration", "0.2", "--video", "--no-figures", "-o", str(tmp_path), "--quiet")
    assert r.returncode == 0, r.stderr
    assert "video.mp4" in r.stdout
    assert (tmp_path / "log.npz").exists() and len(np.load(tmp_path / "log.npz")["t"]) == 100  # 0.2 s at 500 Hz
    rd = imageio.get_reader(str(tmp_path / "video.mp4"), format="FFMPEG")
    try:
        assert rd.count_frames() == round(0.2 * render.FPS)
        assert rd.get_data(0).std() > 10
    finally:
        rd.close()


@needs_render
def test_still_and_replay_pose_from_the_log(tmp_path):
    import numpy as np
    from multicontact.experiment import run_scenario
    from multicontact.scenario import load_scenario
    sc = load_scenario("paper_4_1")
    log = run_scenario(sc, duration=0.2).log
    rep = render.Replay(sc, log, size=(320, 240), shadows=False)
    try:
        k = len(log["t"]) - 1
        rep.set_pose(k)
        assert np.allclose(rep.data.qpos[:rep.nq], log["q"][k])
        # the spring-mounted table's body is where the log saw it
        i = [c.name for c in sc.contacts].index("table")
        bid = rep.model.body(sc.contacts[i].object).id
        assert np.allclose(rep.data.xpos[bid], log["surface_pos"][k, i], atol=1e-9)
        assert rep.frame(k).shape == (240, 320, 3)
    finally:
        rep.close()
    p = render.write_still(sc, tmp_path / "s.png", log, size=(320, 240))
    assert p.stat().st_size > 5000


def test_render_unavailable_is_one_line(monkeypatch):
    """Without EGL the error names what is missing, in one line."""
    def boom(*a, **k):
        raise OSError("libEGL.so.1: cannot open shared object file")
    import mujoco
    monkeypatch.setattr(mujoco, "Renderer", boom)
    with pytest.raises(render.RenderUnavailable) as e:
        render.check_available()
    assert "EGL" in str(e.value) and "\n" not in str(e.value)
