"""The recorder's CDR write path gives the same bag file, byte for byte, as RunRecorder writing the
values (the ROS transports' bags must equal the direct transport's)."""
import numpy as np
import yaml

from pdim_ros.cosim.component import Event, PortSpec
from pdim_ros.io.recording import RunRecorder
from pdim_ros.nodes.codec import PortCodec
from pdim_ros.nodes.recorder import CdrRunRecorder

PORTS = [PortSpec("a/state", (2, 3), kind="joint_state", fields=("position", "velocity"), names=("x", "y", "z")),
         PortSpec("b/force", (4,), kind="array"), PortSpec("c/field", (2, 60), kind="array"),
         PortSpec("faults/t", kind="events")]
STEP_PORTS = ("b/force", "c/field", "faults/t")


def _write(folder, cdr: bool, n=2500):  # ~3.6 MiB of messages: several MCAP chunks
    rng = np.random.default_rng(0)
    vals = [{"a/state": rng.normal(size=(2, 3)), "b/force": rng.normal(size=4), "c/field": rng.normal(size=(2, 60)),
             "faults/t": (Event("disconnect", "ws2.left", (("elements", "primary"),)),) if k == 7 else ()}
            for k in range(n + 1)]
    cls = CdrRunRecorder if cdr else RunRecorder
    with cls(folder, PORTS, dt_ns=100_000, scenario_yaml="name: x\n", metadata={"transport": "t"}) as r:
        if cdr:
            assert r._fast  # the chunk fast path is what is tested here
            c = {p.name: PortCodec(p) for p in PORTS}
            r.write_initial_cdr({"a/state": c["a/state"].encode(vals[0]["a/state"], 0)})
            for k in range(n):
                t = k * 100_000
                r.write_step_cdr(k, t, {p: c[p].encode(vals[k][p], t) for p in STEP_PORTS},
                                 {"a/state": c["a/state"].encode(vals[k + 1]["a/state"], t + 100_000)})
        else:
            r.write_initial({"a/state": vals[0]["a/state"]})
            for k in range(n):
                r.write_step(k, k * 100_000, {p: vals[k][p] for p in STEP_PORTS},
                             {"a/state": vals[k + 1]["a/state"]})
    return folder


def test_cdr_path_writes_the_same_bag(tmp_path):
    a = _write(tmp_path / "values" / "bag", cdr=False)
    b = _write(tmp_path / "cdr" / "bag", cdr=True)
    assert (a / "bag.mcap").read_bytes() == (b / "bag.mcap").read_bytes()
    ma = yaml.safe_load((a / "metadata.yaml").read_text())
    mb = yaml.safe_load((b / "metadata.yaml").read_text())
    assert ma == mb
    # scenario + initial state + per step: /clock, force, field, faults, state
    assert ma["rosbag2_bagfile_information"]["message_count"] == 1 + 1 + 5 * 2500
    # the chunk size limit is reached inside steps (the per-record path) and the chunk write is
    # rosbags' own or CdrRunRecorder's (index packed at once): several chunks, same bytes
    from rosbags.rosbag2.storage_mcap import McapReader

    mcap = McapReader(b / "bag.mcap")
    mcap.open()
    try:
        assert len(mcap.chunks) >= 3
    finally:
        mcap.close()
