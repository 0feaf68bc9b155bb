// Signal encode/decode against hand-computed frames (bits worked out in the comments), the real
// V14/V12 layouts, and random round trips checked against a bit-by-bit reference walk.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "actuation/dbc.h"
#include "actuation/dbc_codec.h"
#include "actuation/signal_codec.h"
#include "tests/actuation/test_util.h"

namespace chicane::actuation {
namespace {

using testing::ReferenceExtract;
using testing::RepoPath;

CanFrame MakeFrame(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) {
  CanFrame f;
  f.id = id;
  f.len = static_cast<std::uint8_t>(bytes.size());
  std::size_t i = 0;
  for (auto b : bytes) f.data[i++] = b;
  return f;
}

double Signal(const DecodedMessage& m, const std::string& name) {
  for (const auto& s : m.signals)
    if (s.name == name) return s.value.physical;
  ADD_FAILURE() << "no signal " << name;
  return std::nan("");
}

class V14Codec : public ::testing::Test {
 protected:
  V14Codec() : codec_(LoadDbcFile(RepoPath("data/dbc/CAN1-INDY-V14.dbc"))) {}
  void ExpectEncodesTo(const std::string& message, const std::map<std::string, double>& values, const CanFrame& expected) {
    std::vector<EncodedSignalReport> report;
    const CanFrame f = codec_.Encode(message, values, &report);
    EXPECT_TRUE(SamePayload(f, expected)) << message;
    for (const auto& r : report) EXPECT_EQ(r.result.status, EncodeStatus::kOk) << r.name;
  }
  DbcCodec codec_;
};

// pt_report_1 (1340) is big-endian. Linear bit numbering from the MSB of byte 0 (position
// = 8*byte + 7 - bit): engine_run_switch 7|1 -> pos 0; engine_state 6|1 -> pos 1;
// throttle_position 5|16 -> pos 2..17; current_gear 21|8 -> pos 18..25; engine_speed_rpm 29|16
// -> pos 26..41; vehicle_speed_kmph 45|16 -> pos 42..57; gear_shift_status 61|3 -> pos 58..60.
// Values: run 1, state 1, throttle 42.5 % (raw 425 = 0000000110101001), gear 3 (00000011),
// rpm 5860 (0001011011100100), speed 201.3 km/h (raw 2013 = 0000011111011101), status 1 (001):
//   11 0000000110101001 00000011 0001011011100100 0000011111011101 001 000
//   = 11000000 01101010 01000000 11000101 10111001 00000001 11110111 01001000
//   = C0 6A 40 C5 B9 01 F7 48
TEST_F(V14Codec, PtReport1BigEndianHandComputed) {
  const CanFrame f = MakeFrame(1340, {0xC0, 0x6A, 0x40, 0xC5, 0xB9, 0x01, 0xF7, 0x48});
  const DecodedMessage m = codec_.Decode(f);
  ASSERT_EQ(m.status, DecodeStatus::kOk);
  EXPECT_EQ(m.message->name, "pt_report_1");
  EXPECT_DOUBLE_EQ(Signal(m, "engine_run_switch"), 1.0);
  EXPECT_DOUBLE_EQ(Signal(m, "engine_state"), 1.0);
  EXPECT_NEAR(Signal(m, "throttle_position"), 42.5, 1e-12);
  EXPECT_DOUBLE_EQ(Signal(m, "current_gear"), 3.0);
  EXPECT_DOUBLE_EQ(Signal(m, "engine_speed_rpm"), 5860.0);
  EXPECT_NEAR(Signal(m, "vehicle_speed_kmph"), 201.3, 1e-9);
  EXPECT_DOUBLE_EQ(Signal(m, "gear_shift_status"), 1.0);
  ExpectEncodesTo("pt_report_1",
                  {{"engine_run_switch", 1}, {"engine_state", 1}, {"throttle_position", 42.5}, {"current_gear", 3},
                   {"engine_speed_rpm", 5860}, {"vehicle_speed_kmph", 201.3}, {"gear_shift_status", 1}},
                  f);
}

// steering_cmd (1402), Intel: steering_motor_ang_cmd 0|11 signed, 0.5 deg. -100.5 deg -> raw -201
// -> 11-bit two's complement 2048 - 201 = 1847 = 0x737: byte0 = 0x37, byte1 bits 0..2 = 0b111.
// steering_motor_cmd_counter 16|8 = 5 -> byte2 = 0x05.
TEST_F(V14Codec, SteeringCmdSignedIntelHandComputed) {
  const CanFrame f = MakeFrame(1402, {0x37, 0x07, 0x05, 0, 0, 0, 0, 0});
  const DecodedMessage m = codec_.Decode(f);
  ASSERT_EQ(m.status, DecodeStatus::kOk);
  EXPECT_DOUBLE_EQ(Signal(m, "steering_motor_ang_cmd"), -100.5);
  EXPECT_DOUBLE_EQ(Signal(m, "steering_motor_cmd_counter"), 5.0);
  ExpectEncodesTo("steering_cmd", {{"steering_motor_ang_cmd", -100.5}, {"steering_motor_cmd_counter", 5}}, f);
}

// accelerator_cmd (1401): acc_pedal_cmd 0|16 signed 0.01 %: 37.25 % -> raw 3725 = 0x0E8D -> 8D 0E;
// counter 16|8 = 200 = 0xC8.
TEST_F(V14Codec, AcceleratorCmdHandComputed) {
  const CanFrame f = MakeFrame(1401, {0x8D, 0x0E, 0xC8, 0, 0, 0, 0, 0});
  const DecodedMessage m = codec_.Decode(f);
  EXPECT_NEAR(Signal(m, "acc_pedal_cmd"), 37.25, 1e-12);
  EXPECT_DOUBLE_EQ(Signal(m, "acc_pedal_cmd_counter"), 200.0);
  ExpectEncodesTo("accelerator_cmd", {{"acc_pedal_cmd", 37.25}, {"acc_pedal_cmd_counter", 200}}, f);
}

// brake_pressure_report (1301, 5 bytes): front 0|13 = 1234 = 0x4D2 -> D2 04; rear 16|13 = 987 =
// 0x3DB -> DB 03; counter 32|8 = 17 = 0x11.
TEST_F(V14Codec, BrakeReportHandComputed) {
  const CanFrame f = MakeFrame(1301, {0xD2, 0x04, 0xDB, 0x03, 0x11});
  const DecodedMessage m = codec_.Decode(f);
  ASSERT_EQ(m.status, DecodeStatus::kOk);
  EXPECT_DOUBLE_EQ(Signal(m, "brake_pressure_fdbk_front"), 1234.0);
  EXPECT_DOUBLE_EQ(Signal(m, "brake_pressure_fdbk_rear"), 987.0);
  EXPECT_DOUBLE_EQ(Signal(m, "brk_pressure_fdbk_counter"), 17.0);
  ExpectEncodesTo("brake_pressure_report",
                  {{"brake_pressure_fdbk_front", 1234}, {"brake_pressure_fdbk_rear", 987}, {"brk_pressure_fdbk_counter", 17}}, f);
}

// misc_report (1304, 5 bytes): battery 0|8 0.1 V: 13.8 V -> 138 = 0x8A; sys_state 8|8 = 9;
// mode_switch_state 16|1 = 1; raptor_rolling_counter 19|8 = 0xB5 = 10110101: its low 5 bits 10101
// fill byte2 bits 3..7 (0xA8, plus the mode bit -> 0xA9) and its high 3 bits 101 byte3 bits 0..2
// (0x05); safety_switch_state 32|3 = 3.
TEST_F(V14Codec, MiscReportStraddlingBytesHandComputed) {
  const CanFrame f = MakeFrame(1304, {0x8A, 0x09, 0xA9, 0x05, 0x03});
  const DecodedMessage m = codec_.Decode(f);
  EXPECT_NEAR(Signal(m, "battery_voltage"), 13.8, 1e-12);
  EXPECT_DOUBLE_EQ(Signal(m, "sys_state"), 9.0);
  EXPECT_DOUBLE_EQ(Signal(m, "mode_switch_state"), 1.0);
  EXPECT_DOUBLE_EQ(Signal(m, "raptor_rolling_counter"), 181.0);
  EXPECT_DOUBLE_EQ(Signal(m, "safety_switch_state"), 3.0);
  ExpectEncodesTo("misc_report",
                  {{"battery_voltage", 13.8}, {"sys_state", 9}, {"mode_switch_state", 1}, {"raptor_rolling_counter", 181},
                   {"safety_switch_state", 3}},
                  f);
}

TEST_F(V14Codec, DecodeFlagsOutOfRange) {
  // wheel_speed_FL 0|16 0.1 km/h, range [0|340]: raw 3500 = 0x0DAC -> 350 km/h, out of range.
  const CanFrame f = MakeFrame(1300, {0xAC, 0x0D, 0, 0, 0, 0, 0, 0});
  const DecodedMessage m = codec_.Decode(f);
  EXPECT_EQ(m.status, DecodeStatus::kOutOfRange);
  EXPECT_NEAR(Signal(m, "wheel_speed_FL"), 350.0, 1e-9);
  bool flagged = false;
  for (const auto& s : m.signals)
    if (s.name == "wheel_speed_FL") flagged = s.value.status == DecodeStatus::kOutOfRange;
  EXPECT_TRUE(flagged);
  EXPECT_EQ(codec_.counters().out_of_range, 1u);
}

TEST_F(V14Codec, EncodeClampsAndReports) {
  std::vector<EncodedSignalReport> report;
  // Range [0|340]: 400 -> 340 (raw 3400 = 0x0D48).
  CanFrame f = codec_.Encode("wheel_speed_report", {{"wheel_speed_FL", 400.0}}, &report);
  EXPECT_EQ(report[0].result.status, EncodeStatus::kClampedToRange);
  EXPECT_DOUBLE_EQ(report[0].result.physical_sent, 340.0);
  EXPECT_EQ(f.data[0], 0x48);
  EXPECT_EQ(f.data[1], 0x0D);
  // desired_gear 0|8 with range [0|0] (unset): clamp to what 8 unsigned bits hold.
  f = codec_.Encode("gear_shift_cmd", {{"desired_gear", 300.0}}, &report);
  EXPECT_EQ(report[0].result.status, EncodeStatus::kClampedToBits);
  EXPECT_EQ(f.data[0], 0xFF);
  f = codec_.Encode("gear_shift_cmd", {{"desired_gear", -2.0}}, &report);
  EXPECT_EQ(report[0].result.status, EncodeStatus::kClampedToBits);
  EXPECT_EQ(f.data[0], 0x00);
  // acc_pedal_cmd: DBC range [-150|655.35] is wider than signed 16 bits x 0.01 (max 327.67).
  f = codec_.Encode("accelerator_cmd", {{"acc_pedal_cmd", 500.0}}, &report);
  EXPECT_EQ(report[0].result.status, EncodeStatus::kClampedToBits);
  EXPECT_NEAR(report[0].result.physical_sent, 327.67, 1e-9);
  f = codec_.Encode("accelerator_cmd", {{"acc_pedal_cmd", -200.0}}, &report);
  EXPECT_EQ(report[0].result.status, EncodeStatus::kClampedToRange);
  EXPECT_NEAR(report[0].result.physical_sent, -150.0, 1e-9);
  // Not finite: the in-range value nearest zero.
  f = codec_.Encode("accelerator_cmd", {{"acc_pedal_cmd", std::nan("")}}, &report);
  EXPECT_EQ(report[0].result.status, EncodeStatus::kNotFinite);
  EXPECT_EQ(f.data[0], 0);
  EXPECT_EQ(f.data[1], 0);
  // Quantisation: 0.5 deg steering steps; 10.3 deg -> 10.5 deg (raw 21).
  f = codec_.Encode("steering_cmd", {{"steering_motor_ang_cmd", 10.3}}, &report);
  EXPECT_EQ(report[0].result.status, EncodeStatus::kOk);
  EXPECT_DOUBLE_EQ(report[0].result.physical_sent, 10.5);
  EXPECT_EQ(f.data[0], 21);
}

TEST_F(V14Codec, CounterWrapsAtModulusNotClamped) {
  const MessageCodec* ct = codec_.FindCodec("ct_report");
  ASSERT_NE(ct, nullptr);
  const SignalCodec& counter = ct->codec(static_cast<std::size_t>(ct->IndexOf("ct_state_rolling_counter")));
  std::uint8_t d[8] = {};
  // 40|8: byte 5. Modulus 8 (public controllers count 0..7): 13 -> 5, 255 -> 7.
  counter.EncodeCounter(13, 8, d);
  EXPECT_EQ(d[5], 5);
  counter.EncodeCounter(255, 8, d);
  EXPECT_EQ(d[5], 7);
  // Modulus 16 exceeds the DBC range [0|9]: 12 is written as is (never clamped); decode flags it.
  counter.EncodeCounter(12, 16, d);
  EXPECT_EQ(d[5], 12);
  EXPECT_EQ(counter.Decode(d).status, DecodeStatus::kOutOfRange);
  EXPECT_TRUE(counter.CheckCounterModulus(256));
  EXPECT_FALSE(counter.CheckCounterModulus(257));
  EXPECT_FALSE(counter.CheckCounterModulus(0));
}

TEST_F(V14Codec, WrongLengthRejectedAndCounted) {
  const CanFrame short_brake = MakeFrame(1400, {0x10, 0x00, 0x01, 0x00});
  const DecodedMessage m = codec_.Decode(short_brake);
  EXPECT_EQ(m.status, DecodeStatus::kWrongLength);
  EXPECT_TRUE(m.signals.empty());
  const CanFrame long_misc = MakeFrame(1304, {1, 2, 3, 4, 5, 6, 7, 8});
  EXPECT_EQ(codec_.Decode(long_misc).status, DecodeStatus::kWrongLength);
  EXPECT_EQ(codec_.counters().wrong_length, 2u);
  EXPECT_EQ(codec_.Decode(MakeFrame(0x123, {1})).status, DecodeStatus::kUnknownId);
  EXPECT_EQ(codec_.counters().unknown_id, 1u);
  EXPECT_EQ(codec_.counters().decoded, 0u);
}

TEST(SignalCodec, SyntheticMultiplexAndExtended) {
  DbcCodec codec(ParseDbc(R"(
BO_ 100 muxed: 8 ECU1
 SG_ selector M : 0|8@1+ (1,0) [0|0] "" ECU2
 SG_ temp_a m0 : 8|16@1- (0.1,-40) [-100|200] "degC" ECU2
 SG_ press_b m1 : 8|12@1+ (2,0) [0|8190] "kPa" ECU2
 SG_ always : 56|8@1+ (1,0) [0|0] "" ECU2
BO_ 2147484000 ext_msg: 4 ECU2
 SG_ big_signed : 7|12@0- (0.5,0) [0|0] "deg" ECU1
 SG_ gear : 20|4@1+ (1,0) [0|15] "" ECU1
VAL_ 2147484000 gear 0 "N" 1 "first" 2 "second" ;
)"));
  // selector 1, press_b 8|12 factor 2: 1000 kPa -> raw 500 = 0x1F4 -> byte1 F4, byte2 low nibble 1;
  // always 56|8 = 0x7E.
  CanFrame f = MakeFrame(100, {0x01, 0xF4, 0x01, 0, 0, 0, 0, 0x7E});
  DecodedMessage m = codec.Decode(f);
  ASSERT_EQ(m.signals.size(), 3u);  // temp_a (m0) is not present
  EXPECT_DOUBLE_EQ(Signal(m, "press_b"), 1000.0);
  EXPECT_DOUBLE_EQ(Signal(m, "always"), 126.0);
  CanFrame e = codec.Encode("muxed", {{"selector", 1}, {"press_b", 1000}, {"always", 126}, {"temp_a", 99}}, nullptr);
  EXPECT_TRUE(SamePayload(e, f));  // temp_a is not written while selector is 1
  // selector 0, temp_a 8|16 signed (0.1, -40): 25.5 degC -> raw 655 = 0x028F -> 8F 02.
  f = MakeFrame(100, {0x00, 0x8F, 0x02, 0, 0, 0, 0, 0});
  m = codec.Decode(f);
  EXPECT_NEAR(Signal(m, "temp_a"), 25.5, 1e-12);
  e = codec.Encode("muxed", {{"selector", 0}, {"temp_a", 25.5}, {"press_b", 1000}}, nullptr);
  EXPECT_TRUE(SamePayload(e, f));

  // Extended id 352; big_signed 7|12 Motorola: -37.5 deg -> raw -75 -> 4096-75 = 4021 = 0xFB5:
  // linear positions 0..11 = byte0 (FB) and byte1 bits 7..4 (0101 -> 0x50); gear 20|4 = 2 -> byte2 0x20.
  f = MakeFrame(352, {0xFB, 0x50, 0x20, 0x00});
  f.extended = true;
  m = codec.Decode(f);
  ASSERT_EQ(m.status, DecodeStatus::kOk);
  EXPECT_DOUBLE_EQ(Signal(m, "big_signed"), -37.5);
  EXPECT_DOUBLE_EQ(Signal(m, "gear"), 2.0);
  EXPECT_EQ(m.signals[1].label, "second");
  e = codec.Encode("ext_msg", {{"big_signed", -37.5}, {"gear", 2}}, nullptr);
  EXPECT_TRUE(SamePayload(e, f));
  f.extended = false;
  EXPECT_EQ(codec.Decode(f).status, DecodeStatus::kUnknownId);
}

TEST(SignalCodec, FloatSignals) {
  DbcCodec codec(ParseDbc(R"(
BO_ 10 floats: 8 X
 SG_ f32 : 0|32@1- (1,0) [0|0] "" X
 SG_ f32b : 39|32@0- (2,1) [0|0] "" X
SIG_VALTYPE_ 10 f32 : 1;
SIG_VALTYPE_ 10 f32b : 1;
)"));
  // 1.5f = 0x3FC00000, little endian -> 00 00 C0 3F. f32b: physical 8 = 2*3.5+1, 3.5f = 0x40600000
  // big endian from byte 4 -> 40 60 00 00.
  const CanFrame f = MakeFrame(10, {0x00, 0x00, 0xC0, 0x3F, 0x40, 0x60, 0x00, 0x00});
  const DecodedMessage m = codec.Decode(f);
  EXPECT_DOUBLE_EQ(Signal(m, "f32"), 1.5);
  EXPECT_DOUBLE_EQ(Signal(m, "f32b"), 8.0);
  EXPECT_TRUE(SamePayload(codec.Encode("floats", {{"f32", 1.5}, {"f32b", 8.0}}, nullptr), f));
}

// Random raw values for every signal of every message, encoded through the physical value, must
// come back bit-exactly, sit where the bit-by-bit reference walk says, and decode to the same
// physical value.
class RandomRoundTrip : public ::testing::TestWithParam<const char*> {};

TEST_P(RandomRoundTrip, AllMessages) {
  const Dbc dbc = LoadDbcFile(RepoPath(GetParam()));
  std::mt19937_64 rng(20261213);
  int checked = 0;
  for (const auto& msg : dbc.messages) {
    if (msg.dlc == 0) continue;
    const MessageCodec codec(msg);
    for (int trial = 0; trial < 50; ++trial) {
      std::vector<double> values(codec.signal_count());
      std::vector<std::int64_t> raws(codec.signal_count());
      for (std::size_t i = 0; i < values.size(); ++i) {
        const DbcSignal& s = msg.signals[i];
        const SignalCodec& sc = codec.codec(i);
        // Raw values whose physical value lies inside the encode limits (range and bits).
        const double lo_raw = std::ceil((sc.physical_min() - s.offset) / s.factor - 1e-9);
        const double hi_raw = std::floor((sc.physical_max() - s.offset) / s.factor + 1e-9);
        std::uniform_int_distribution<std::int64_t> dist(static_cast<std::int64_t>(std::min(lo_raw, hi_raw)),
                                                         static_cast<std::int64_t>(std::max(lo_raw, hi_raw)));
        raws[i] = dist(rng);
        values[i] = static_cast<double>(raws[i]) * s.factor + s.offset;
      }
      CanFrame frame;
      std::vector<EncodeResult> results(values.size());
      const EncodeStatus st = codec.Encode(values, &frame, results);
      // Overlapping signals (a few IAC messages define two signals on the same bits) can only
      // round-trip one of them; skip those pairs.
      std::vector<SignalValue> decoded(values.size());
      ASSERT_NE(codec.Decode(frame, decoded), DecodeStatus::kWrongLength);
      for (std::size_t i = 0; i < values.size(); ++i) {
        const DbcSignal& s = msg.signals[i];
        bool overlapped = false;
        for (std::size_t j = i + 1; j < values.size(); ++j) {
          std::uint8_t a[8] = {}, b[8] = {};
          codec.codec(i).InsertBits(~0ull, a);
          codec.codec(j).InsertBits(~0ull, b);
          for (int k = 0; k < 8; ++k) overlapped = overlapped || (a[k] & b[k]) != 0;
        }
        if (overlapped) continue;
        EXPECT_EQ(st, EncodeStatus::kOk) << msg.name;
        const std::uint64_t mask = s.length_bits == 64 ? ~0ull : ((1ull << s.length_bits) - 1);
        const std::uint64_t expected_bits = static_cast<std::uint64_t>(raws[i]) & mask;
        EXPECT_EQ(ReferenceExtract(frame.data.data(), s.start_bit, s.length_bits, s.byte_order == ByteOrder::kIntel),
                  expected_bits)
            << msg.name << "." << s.name;
        EXPECT_EQ(decoded[i].raw, raws[i]) << msg.name << "." << s.name;
        EXPECT_DOUBLE_EQ(decoded[i].physical, values[i]) << msg.name << "." << s.name;
        EXPECT_EQ(decoded[i].status, DecodeStatus::kOk) << msg.name << "." << s.name << " = " << values[i];
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 5000);
}

TEST_P(RandomRoundTrip, PhysicalValuesQuantiseWithinHalfAStep) {
  const Dbc dbc = LoadDbcFile(RepoPath(GetParam()));
  std::mt19937_64 rng(7);
  for (const auto& msg : dbc.messages) {
    if (msg.dlc == 0) continue;
    const MessageCodec codec(msg);
    for (std::size_t i = 0; i < codec.signal_count(); ++i) {
      const SignalCodec& sc = codec.codec(i);
      std::uniform_real_distribution<double> dist(sc.physical_min(), sc.physical_max());
      for (int trial = 0; trial < 20; ++trial) {
        const double v = dist(rng);
        std::uint8_t d[8] = {};
        const EncodeResult r = sc.Encode(v, d);
        EXPECT_EQ(r.status, EncodeStatus::kOk);
        const SignalValue back = sc.Decode(d);
        EXPECT_DOUBLE_EQ(back.physical, r.physical_sent);
        EXPECT_LE(std::fabs(back.physical - v), std::fabs(sc.factor()) * (0.5 + 1e-9) + 1e-12)
            << msg.name << "." << msg.signals[i].name;
        EXPECT_EQ(back.status, DecodeStatus::kOk) << msg.name << "." << msg.signals[i].name;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(IacCan1, RandomRoundTrip,
                         ::testing::Values("data/dbc/CAN1-INDY-V14.dbc", "data/dbc/CAN1-INDY-V12.dbc",
                                           "config/can/CAN1-AV24-derived.dbc"));

}  // namespace
}  // namespace chicane::actuation
