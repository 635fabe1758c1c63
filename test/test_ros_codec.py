"""The message codec of the ROS layer: port values <-> CDR bytes and rclpy messages.

Exact checks (no tolerance): the codec moves float64 values and integer stamps; anything but
bit equality would break the transports' bit-identical results.
"""
import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message

from pdim_ros.cosim.component import Event, PortSpec
from pdim_ros.io import msgconv
from pdim_ros.io.recording import TYPESTORE, fields_to_rosbags
from pdim_ros.nodes import codec as C
from pdim_ros.physics.layout import COORDINATE_NAMES

SPECS = [
    PortSpec("vehicle/state", (2, 42), kind="joint_state", fields=("position", "velocity"), names=COORDINATE_NAMES),
    PortSpec("contact/generalized_forces", (1, 42), kind="joint_state", fields=("effort",), names=COORDINATE_NAMES),
    PortSpec("x/vel_eff", (2, 3), kind="joint_state", fields=("velocity", "effort"), names=("a", "bb", "ccc")),
    PortSpec("contact/wheels", (8, 5), kind="array", names=("Q", "Y", "N", "xi", "derailed")),
    PortSpec("wall/state", (2, 37), kind="array", fields=("displacement", "velocity")),
    PortSpec("x/vector", (3,), kind="array"),
    PortSpec("x/scalar", (), kind="array"),
    PortSpec("faults/axle", kind="events"),
]
EVENTS = (Event("disconnect", "ws2.left", (("elements", "primary"),)), Event("note", "ü-target", ()))


def _value(spec, rng, i):
    if spec.kind == "events":
        return EVENTS[: i % 3]
    v = rng.normal(size=spec.shape) * 10.0 ** rng.integers(-300, 300, size=spec.shape)
    if spec.shape:
        v.flat[0] = -0.0
    return v


def _equal(spec, a, b):
    if spec.kind == "events":
        return a == b
    return np.asarray(a).shape == np.asarray(b).shape and np.asarray(a).tobytes() == np.asarray(b).tobytes()


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: s.name)
def test_encode_is_the_rosbags_serialization_and_decodes_back(spec):
    rng = np.random.default_rng(7)
    codec = C.PortCodec(spec)
    for i, stamp in enumerate([0, 1, 999_999_999, 1_000_000_000, 123_456_789_012]):
        v = _value(spec, rng, i)
        b = codec.encode(v, stamp)
        ref = bytes(TYPESTORE.serialize_cdr(fields_to_rosbags(spec, msgconv.to_fields(spec, v, stamp)),
                                            msgconv.MSGTYPE[spec.kind]))
        assert b == ref
        st, back = codec.decode(b)
        assert st == stamp and _equal(spec, back, v)


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: s.name)
def test_rclpy_reads_our_bytes_and_we_read_rclpys(spec):
    """rmw's serializer leaves padding bytes unset and may append bytes: decode must not care."""
    rng = np.random.default_rng(3)
    codec = C.PortCodec(spec)
    for i in range(3):
        v = _value(spec, rng, i)
        msg = codec.to_msg(v, 42_000_000_017)
        assert deserialize_message(codec.encode(v, 42_000_000_017), codec.msg_type) == msg
        st, back = codec.decode(serialize_message(msg))
        assert st == 42_000_000_017 and _equal(spec, back, v)
        st, back = codec.from_msg(msg)
        assert st == 42_000_000_017 and _equal(spec, back, v)


def test_decode_rejects_a_message_of_another_port():
    a = C.PortCodec(SPECS[0])
    b = C.PortCodec(PortSpec("y", (2, 3), kind="joint_state", fields=("position", "velocity"), names=("a", "b", "c")))
    with pytest.raises(C.CodecError, match="joint names"):
        b.decode(a.encode(np.zeros((2, 42)), 5))
    arr = C.PortCodec(SPECS[3])
    with pytest.raises(C.CodecError, match="40 values, 74 expected"):
        C.PortCodec(SPECS[4]).decode(arr.encode(np.zeros((8, 5)), 5))
    with pytest.raises(C.CodecError, match="CDR"):
        arr.decode(b"\x01\x00\x00\x00")


def test_control_messages_round_trip_through_rclpy():
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import Header, String

    for t in (0, 5, 10**9, 86_400 * 10**9 + 7):
        m = deserialize_message(C.encode_clock(t), Clock)
        assert msgconv.join_ns(m.clock.sec, m.clock.nanosec) == t
        assert C.decode_clock(serialize_message(m)) == t
        h = deserialize_message(C.encode_header(t, "wheel_rail_contact"), Header)
        assert (msgconv.join_ns(h.stamp.sec, h.stamp.nanosec), h.frame_id) == (t, "wheel_rail_contact")
        assert C.decode_header(serialize_message(h)) == (t, "wheel_rail_contact")
    text = "name: s3\nrun: {dt_s: 1.0e-4}\n# é"
    assert deserialize_message(C.encode_string(text), String).data == text
    assert C.decode_string(serialize_message(String(data=text))) == text


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: s.name)
def test_canonical_recognises_our_bytes_and_rejects_others(spec):
    """The recorder writes a message as received only when it is the codec's own encoding."""
    rng = np.random.default_rng(11)
    codec = C.PortCodec(spec)
    for i in range(3):
        v = _value(spec, rng, i)
        b = codec.encode(v, 77_000_000_123)
        if spec.kind == "events":
            if v:
                assert codec.canonical(b) is None  # variable layout: always decoded and re-encoded
            else:  # the usual message, no events: recognised (and decoded without parsing)
                assert codec.canonical(b) == (77_000_000_123, b) and codec.decode(b) == (77_000_000_123, ())
                assert codec.canonical(b + b"\x00" * 4) == (77_000_000_123, b)
            continue
        assert codec.canonical(b) == (77_000_000_123, b)
        assert codec.canonical(b + b"\x00" * ((-len(b)) % 4)) == (77_000_000_123, b)  # DDS alignment bytes
        rmw = serialize_message(codec.to_msg(v, 77_000_000_123))
        got = codec.canonical(rmw)
        assert got is None or got == (77_000_000_123, b)  # rmw leaves padding unset: only if it is zero
        tampered = bytearray(b)
        at = codec._js_offsets[0] + 7 if spec.kind == "joint_state" else len(b) - 1  # a byte of a double
        tampered[at] ^= 0x7F  # still the canonical layout, another value
        st, tb = codec.canonical(bytes(tampered))
        assert tb == bytes(tampered) and codec.decode(tb)[0] == st


@pytest.mark.parametrize("spec", [s for s in SPECS if s.kind != "events"], ids=lambda s: s.name)
def test_canonical_rejects_any_changed_fixed_byte(spec):
    """Every byte outside the stamp and the doubles is fixed by the port: a message differing in
    any of them (padding, a count, a name, the label's terminator) is not taken as it is (the
    recorder then decodes and re-encodes it, so the bag holds the canonical bytes)."""
    codec = C.PortCodec(spec)
    v = np.arange(int(np.prod(spec.shape)), dtype=float).reshape(spec.shape) + 0.5
    b = codec.encode(v, 1_234_567)
    t, value = codec.decode(b)
    assert t == 1_234_567 and value.tobytes() == v.tobytes()
    if spec.kind == "joint_state":
        fixed = [i for a, e, _ in codec._js_checks for i in range(a, e)]
    else:
        label_end = 12 + len(b"stamp_ns=1234567") + 1
        fixed = list(range(4, 12)) + list(range(label_end - 1, len(b) - 8 * codec._arr_total))
    assert len(fixed) > 8
    for i in fixed:
        bad = bytearray(b)
        bad[i] ^= 0x01
        assert codec.canonical(bytes(bad)) is None, i
    if spec.kind == "array":  # a stamp with a leading zero is a valid message, but not our bytes
        from pdim_ros.io.cdr import _Writer

        w = _Writer()
        w.u32(codec._arr_ndims)
        w.string("stamp_ns=01234567")
        w.align(4)
        w.raw(codec._arr_size0 + codec._arr_dims_tail)
        w.u32(0)
        w.doubles(v.ravel())
        lead = w.getvalue()
        assert codec.decode(lead)[0] == 1_234_567 and codec.canonical(lead) is None

