"""The recorder node: a lockstep participant that records every port of every step, losslessly.

``ros2 run pdim_ros recorder --ros-args -p bag:=bags/run1`` parameters::

    bag            string  the rosbag2 folder to create (must not exist)
    scenario_file  string  scenario YAML; empty: from /pdim/scenario
    scene          bool    also write the Foxglove scene (scene.mcap) into the bag folder at the end
    transport      string  label stored in the bag metadata

It subscribes to every port named in the coordinator's wiring (/pdim/wiring), collects the
messages of step k (the outputs for t_k and the integrator outputs stamped t_{k+1}), writes them
through :class:`pdim_ros.io.recording.RunRecorder` (canonical order: the arrival order never
matters) and only then acknowledges t_k, so the coordinator cannot run ahead of the bag. The bag
is closed on ``end``, on ``abort``, on Ctrl-C and on failure: it is readable up to the last
complete step.

Messages are re-encoded with :class:`pdim_ros.nodes.codec.PortCodec` (zero padding), whose bytes
are those rosbags' serializer writes for the same values, so the bag of a ROS run and of a
``direct`` run hold the same bytes.
"""
from __future__ import annotations

import array
import collections
import io
import json
import struct
import sys
from pathlib import Path

from std_msgs.msg import Header, String

from pdim_ros.io.recording import RunRecorder
from pdim_ros.nodes import codec
from pdim_ros.nodes.component_node import ScenarioNode
from pdim_ros.nodes.lockstep import (
    EXIT_ERROR, QOS_DATA, QOS_LATCHED, RECORDER, TOPIC_ACK, TOPIC_STATUS, TOPIC_WIRING, ParameterError, declare,
    port_topic, spec_from_json, status_message)

__all__ = ["RecorderNode", "CdrRunRecorder", "main"]

#: an MCAP Message record up to its data: opcode 0x05, record length, channel id, sequence 0,
#: log time, publish time
_REC = struct.Struct("<BQHIQQ")

_U32 = struct.Struct("<I")
_U64 = struct.Struct("<Q")
_HI = struct.Struct("<HI")
_HQ = struct.Struct("<HQ")
_QQQI = struct.Struct("<QQQI")
_QQQQI = struct.Struct("<QQQQI")


def _widen_times(w, st, ch, t_min: int, t_max: int) -> None:
    """Stretch the bag writer's (w), the MCAP storage's (st) and the open chunk's (ch) time ranges
    over [t_min, t_max], as rosbags' writer does per message (plain compares: on the hot path)."""
    if t_min < w.min_timestamp:
        w.min_timestamp = t_min
    if t_max > w.max_timestamp:
        w.max_timestamp = t_max
    if t_min < st.message_start_time:
        st.message_start_time = t_min
    if t_max > st.message_end_time:
        st.message_end_time = t_max
    if t_min < ch.message_start_time:
        ch.message_start_time = t_min
    if t_max > ch.message_end_time:
        ch.message_end_time = t_max


class CdrRunRecorder(RunRecorder):
    """RunRecorder that also accepts already serialized CDR messages (the canonical bytes of
    :class:`~pdim_ros.nodes.codec.PortCodec`, identical to what RunRecorder would serialize).

    With rosbags' MCAP storage (rosbags 0.11, chunk compression) a step's messages are appended
    to the open chunk directly - the same records ``McapWriter.write`` makes, without its
    per-message BytesIO (~10 us -> ~2 us a message; the bags are byte-identical, a test checks
    it); any other storage or compression mode goes through ``Writer.write``."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        w = self._writer
        st = getattr(w, "storage", None)
        self._fast = (type(st).__name__ == "McapWriter" and hasattr(st, "chunk") and hasattr(st, "close_chunk")
                      and hasattr(st, "channel_stats") and getattr(w, "compression_mode", None) is not None
                      and getattr(w.compression_mode, "name", "") != "MESSAGE" and hasattr(w, "counts")
                      and hasattr(w, "min_timestamp") and hasattr(w, "max_timestamp"))
        self._cid = {}
        if (self._fast and sys.byteorder == "little" and array.array("Q").itemsize == 8
                and all(hasattr(st, a) for a in ("compressor", "chunks", "bio", "compression"))
                and not hasattr(st, "_pdim_close_chunk")):
            # the chunk's message index in a few pack calls instead of two write_uint64 per message
            st._pdim_close_chunk = st.close_chunk
            st.close_chunk = self._close_chunk

    def _close_chunk(self) -> None:
        """rosbags' McapWriter.close_chunk, byte for byte (chunk record, message index records,
        chunk index entry), with the per-message index entries packed at once."""
        st = self._writer.storage
        ch = st.chunk
        raw = ch.bio.getvalue()
        compressed = st.compressor(raw)
        comp = st.compression.encode()
        start, end = ch.message_start_time, ch.message_end_time
        rec = b"".join((_QQQI.pack(start, end, len(raw), 0), _U32.pack(len(comp)), comp,
                        _U64.pack(len(compressed)), compressed))
        bio = st.bio
        chunk_start = bio.tell()
        bio.write(b"\x06" + _U64.pack(len(rec)) + rec)
        chunk_end = bio.tell()
        offsets = []
        for cid, msgs in ch.msgs.items():
            offsets.append((cid, bio.tell()))
            index = array.array("Q", [x for m in msgs for x in m]).tobytes()
            body = _HI.pack(cid, len(msgs) * 16) + index
            bio.write(b"\x07" + _U64.pack(len(body)) + body)
        entry = io.BytesIO()
        entry.write(b"".join((_QQQQI.pack(start, end, chunk_start, chunk_end - chunk_start, len(offsets) * 10),
                              b"".join(_HQ.pack(cid, off) for cid, off in offsets),
                              _U64.pack(bio.tell() - chunk_end), _U32.pack(len(comp)), comp,
                              _U64.pack(len(compressed)), _U64.pack(len(raw)))))
        st.chunks.append(entry)
        st.chunk = type(ch)(2**63 - 1, 0, io.BytesIO(), collections.defaultdict(list))

    def _put(self, conn, t: int, data: bytes) -> None:
        if not self._fast:
            self._writer.write(conn, t, data)
            return
        w = self._writer
        st = w.storage
        cid = conn.id
        ch = st.chunk
        _widen_times(w, st, ch, t, t)
        st.channel_stats[cid] += 1
        bio = ch.bio
        ch.msgs[cid].append((t, bio.tell()))
        bio.write(_REC.pack(5, 22 + len(data), cid, 0, t, t) + data)
        w.counts[cid] += 1
        if bio.tell() > 2**20:
            st.close_chunk()

    def write_initial_cdr(self, cdr_t0: dict[str, bytes]) -> None:
        self._put(self._scenario_conn, 0, codec.encode_string(self._scenario_yaml))
        for name in sorted(cdr_t0):
            self._put(self._conns[name], 0, cdr_t0[name])

    def write_step_cdr(self, k: int, t_k_ns: int, cdr_t_k: dict[str, bytes], cdr_t_k1: dict[str, bytes]) -> None:
        t_k1 = t_k_ns + self.dt_ns
        if self._fast:
            conns = self._conns
            recs = [(self._clock.id, t_k_ns, codec.encode_clock(t_k_ns))]
            recs += [(conns[name].id, t_k_ns, cdr_t_k[name]) for name in sorted(cdr_t_k)]
            recs += [(conns[name].id, t_k1, cdr_t_k1[name]) for name in sorted(cdr_t_k1)]
            if self._put_step(recs, t_k_ns, t_k1 if cdr_t_k1 else t_k_ns):
                self.steps_written = k + 1
                return
        self._put(self._clock, t_k_ns, codec.encode_clock(t_k_ns))
        for name in sorted(cdr_t_k):
            self._put(self._conns[name], t_k_ns, cdr_t_k[name])
        for name in sorted(cdr_t_k1):
            self._put(self._conns[name], t_k1, cdr_t_k1[name])
        self.steps_written = k + 1

    def _put_step(self, recs: list, t_min: int, t_max: int) -> bool:
        """Append a step's records (connection id, stamp, CDR) to the open chunk in one write:
        the same bytes, offsets, statistics and message index as one :meth:`_put` each, when the
        chunk does not reach its size limit within them (then False: the caller puts them one by
        one, so the chunk is closed after the same record)."""
        w = self._writer
        st = w.storage
        ch = st.chunk
        bio = ch.bio
        pos = bio.tell()
        parts = []
        offsets = []
        rec = _REC.pack
        for cid, t, data in recs:
            n = len(data)
            parts.append(rec(5, 22 + n, cid, 0, t, t))
            parts.append(data)
            offsets.append(pos)
            pos += 31 + n
        if pos > 2**20:
            return False
        bio.write(b"".join(parts))
        _widen_times(w, st, ch, t_min, t_max)
        stats, msgs, counts = st.channel_stats, ch.msgs, w.counts
        for (cid, t, _), off in zip(recs, offsets):
            stats[cid] += 1
            msgs[cid].append((t, off))
            counts[cid] += 1
        return True


class RecorderNode(ScenarioNode):
    """See the module docstring."""

    def __init__(self, *, bag: str = "", scenario=None, context=None, parameter_overrides=None,
                 transport: str = "ros", scene: bool = True, node_name: str = "recorder"):
        super().__init__(node_name, scenario=scenario, context=context, parameter_overrides=parameter_overrides)
        self.bag = Path(declare(self, "bag", bag, "rosbag2 folder to create (must not exist)"))
        self.write_scene = declare(self, "scene", scene, "write the Foxglove scene (scene.mcap) at the end")
        self.transport = declare(self, "transport", transport, "transport label stored in the bag metadata")
        if not str(self.bag) or str(self.bag) == ".":
            raise ParameterError("parameter 'bag' is required (the rosbag2 folder to create)")
        if self.bag.exists():
            raise ParameterError(f"parameter 'bag': {self.bag} exists already (a run never overwrites a bag)")
        self.ack_pub = self.create_publisher(Header, TOPIC_ACK, QOS_DATA)
        self.status_pub = self.create_publisher(String, TOPIC_STATUS, QOS_LATCHED)
        self.rec: CdrRunRecorder | None = None
        self.wiring = None
        self._pending: dict[int, dict[str, bytes]] = {}
        self._k = 0
        self._initial_done = False
        self._last_status = None
        self.closed = False

    def configure(self, scenario) -> None:
        self.publish(self.status_pub, status_message(RECORDER, self.get_name(), "RECORDER", (), (), {}, 0,
                                               waiting="the wiring (published when every component is up)"))
        self.sub_raw(TOPIC_WIRING, self._on_wiring, QOS_LATCHED, String)

    def _on_wiring(self, data: bytes) -> None:
        if self.wiring is not None:
            return
        w = json.loads(codec.decode_string(data))
        self.wiring = w
        self.dt_ns = int(w["dt_ns"])
        self.ports = {p: spec_from_json(d["spec"]) for p, d in w["ports"].items()}
        self.integrator_ports = sorted(p for p, d in w["ports"].items() if d["stage"] == "INTEGRATOR")
        self.step_ports = sorted(p for p, d in w["ports"].items() if d["stage"] != "INTEGRATOR")
        self.codecs = {p: codec.codec_for(s) for p, s in self.ports.items()}
        try:
            self.rec = CdrRunRecorder(self.bag, self.ports, dt_ns=self.dt_ns, scenario_yaml=self.scenario.to_yaml(),
                                      scenario_name=self.scenario.name, metadata={"transport": self.transport})
        except Exception as e:
            msg = f"recorder: cannot create the bag {self.bag}: {type(e).__name__}: {e}"
            self.publish(self.status_pub, status_message(RECORDER, self.get_name(), "RECORDER", (), (), {}, 0, error=msg))
            self.finish(EXIT_ERROR, msg)
            return
        for p, cd in self.codecs.items():
            self.sub_raw(port_topic(p), self._make_cb(p, cd), QOS_DATA, cd.msg_type)
        self._send_status()

    def _send_status(self) -> None:
        state = self.ack_pub.get_subscription_count()
        if state != self._last_status:
            self._last_status = state
            self.publish(self.status_pub, status_message(RECORDER, self.get_name(), "RECORDER", self.ports.values(), (),
                                                   {}, state))

    def poll(self, now: float) -> None:
        super().poll(now)
        if self.rec is not None and self._k == 0 and not self.done:
            self._send_status()

    def _make_cb(self, port: str, cd):
        # pending[t_k] holds the messages of step k: the outputs stamped t_k and the integrator
        # outputs stamped t_k+1 (the t_0 ones, the initial values, under -dt)
        pending = self._pending
        shift = self.dt_ns if port in self.integrator_ports else 0
        layout, decode, encode = cd._layout, cd.decode, cd.encode  # (layout: canonical() without a call)
        n_initial = len(self.integrator_ports)
        n_step = n_initial + len(self.step_ports)

        def on_msg(data: bytes) -> None:
            lay = layout(data)
            if lay is None:  # another serializer's bytes: re-encode (zero padding, no frame_id)
                stamp, value = decode(data)
                b = encode(value, stamp)
            else:
                stamp, end = lay[0], lay[1]
                b = data if len(data) == end and type(data) is bytes else bytes(data[:end])
            step = stamp - shift
            slot = pending.get(step)
            if slot is None:
                slot = pending[step] = {}
            elif port in slot:
                raise RuntimeError(f"recorder: a second message on {port} stamped {stamp} ns")
            slot[port] = b
            if len(slot) == (n_step if step >= 0 else n_initial) and step <= self._k * self.dt_ns:
                self._try_write()

        return on_msg

    def _try_write(self) -> None:
        pending, dt = self._pending, self.dt_ns
        if not self._initial_done:
            s0 = pending.get(-dt, {})
            if len(s0) < len(self.integrator_ports):
                return
            self.rec.write_initial_cdr(s0)
            pending.pop(-dt, None)
            self._initial_done = True
        n_step = len(self.step_ports) + len(self.integrator_ports)
        step_ports, integrator_ports = self.step_ports, self.integrator_ports
        while True:
            t = self._k * dt
            slot = pending.get(t)
            if slot is None or len(slot) < n_step:
                return
            del pending[t]
            self.rec.write_step_cdr(self._k, t, {p: slot[p] for p in step_ports},
                                    {p: slot[p] for p in integrator_ports})
            self.publish(self.ack_pub, codec.encode_header(t, RECORDER))
            self._k += 1

    def close(self) -> None:
        if self.rec is not None and not self.closed:
            self.closed = True
            self.rec.close()
            if self.write_scene and self.rec.steps_written > 0 and "vehicle/state" in self.ports:
                try:
                    from pdim_ros.io.scene import write_scene

                    write_scene(self.bag, self.scenario)
                except ImportError:
                    pass
                except Exception as e:  # the bag is what matters; the scene is a view of it
                    self.get_logger().error(f"scene.mcap not written: {type(e).__name__}: {e}")

    def on_end(self, n_steps: int) -> None:
        self.close()
        self.publish(self.ack_pub, codec.encode_header(n_steps * self.dt_ns, RECORDER))
        super().on_end(n_steps)

    def on_abort(self, reason: str) -> None:
        self.close()
        super().on_abort(reason)

    def on_interrupt(self) -> None:
        self.close()

    def on_failure(self, reason: str) -> None:
        self.close()

    def destroy_node(self):
        self.close()
        return super().destroy_node()


def main(argv=None) -> int:
    from pdim_ros.nodes.process import run_node_process

    return run_node_process(lambda context: RecorderNode(context=context), argv if argv is not None else sys.argv)


if __name__ == "__main__":
    sys.exit(main())
