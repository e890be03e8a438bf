#include "whirl/link/protocol.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace whirl::link {
namespace {

using nlohmann::json;

std::optional<Refusal> Parse(const std::vector<std::string>& parts, Request* out = nullptr) {
  Request scratch;
  std::vector<std::string_view> views(parts.begin(), parts.end());
  return ParseRequest(views, out != nullptr ? out : &scratch);
}

std::string HeartbeatHeader(json fields) { return MakeHeader("s1", 3, MessageType::kHeartbeat, std::move(fields)).dump(); }

void ExpectRefused(const std::optional<Refusal>& r, ErrorCode code, const std::string& in_message) {
  ASSERT_TRUE(r.has_value()) << "not refused; wanted " << ToString(code);
  EXPECT_EQ(r->code, code) << ToString(r->code) << ": " << r->message;
  EXPECT_NE(r->message.find(in_message), std::string::npos) << r->message;
}

TEST(ProtocolTest, AWellFormedRequestParses) {
  Request req;
  const auto r = Parse({MakeHeader("s1", 7, MessageType::kExecute, {{"frames", 2}, {"ttl_s", 0.5}, {"t", 12.0}}).dump(),
                        std::string("\x89PNG", 4), std::string(10, '\0')},
                       &req);
  ASSERT_FALSE(r.has_value()) << r->message;
  EXPECT_EQ(req.header.type, MessageType::kExecute);
  EXPECT_EQ(req.header.session, "s1");
  EXPECT_EQ(req.header.seq, 7);
  EXPECT_EQ(req.header.ttl_s, 0.5);
  EXPECT_EQ(req.header.t_s, 12.0);
  ASSERT_EQ(req.frames.size(), 2u);
  EXPECT_EQ(req.frames[1].size(), 10u);
}

TEST(ProtocolTest, MalformedHeadersAreBadMessages) {
  ExpectRefused(Parse({}), ErrorCode::kBadMessage, "empty");
  ExpectRefused(Parse({"\xff\xfe garbage"}), ErrorCode::kBadMessage, "not valid JSON");
  ExpectRefused(Parse({"[1, 2]"}), ErrorCode::kBadMessage, "JSON object");
  ExpectRefused(Parse({R"({"v": 1, "session": "s", "seq": 1, "type": "dance"})"}), ErrorCode::kBadMessage,
                "unknown type 'dance'");
  ExpectRefused(Parse({R"({"v": 1, "session": "s", "seq": "1", "type": "stop"})"}), ErrorCode::kBadMessage,
                "seq: must be an integer");
  ExpectRefused(Parse({R"({"v": 1, "session": 5, "seq": 1, "type": "stop"})"}), ErrorCode::kBadMessage, "session");
  ExpectRefused(Parse({R"({"v": 1, "session": "s", "seq": 1, "type": "stop", "ttl_s": 1e400})"}),
                ErrorCode::kBadMessage, "not valid JSON");
  ExpectRefused(Parse({R"({"v": 1, "session": "s", "seq": 1, "type": "stop", "ttl_s": -1})"}),
                ErrorCode::kBadMessage, "ttl_s");
}

TEST(ProtocolTest, AnotherVersionIsRefusedAsSuch) {
  ExpectRefused(Parse({R"({"v": 2, "session": "s", "seq": 1, "type": "hello"})"}), ErrorCode::kBadVersion,
                "version 1");
  ExpectRefused(Parse({R"({"session": "s", "seq": 1, "type": "hello"})"}), ErrorCode::kBadMessage, "v: missing");
}

TEST(ProtocolTest, FramesMustBeTheOnesTheHeaderLists) {
  ExpectRefused(Parse({HeartbeatHeader({{"frames", 2}}), "a"}), ErrorCode::kBadMessage, "lists 2 binary frames, the message has 1");
  ExpectRefused(Parse({HeartbeatHeader({}), "stray"}), ErrorCode::kBadMessage, "lists 0");
  ExpectRefused(Parse({HeartbeatHeader({{"frames", 100000}})}), ErrorCode::kBadMessage, "frames: must be in");
}

TEST(ProtocolTest, OversizedPartsAreRefusedBeforeParsing) {
  std::string big_header = HeartbeatHeader({{"pad", std::string(kMaxHeaderBytes, 'x')}});
  ExpectRefused(Parse({big_header}), ErrorCode::kBadMessage, "above the limit");
  // A frame just above 64 MiB, whatever the header says.
  std::vector<std::string> parts = {HeartbeatHeader({{"frames", 1}}), std::string(kMaxFrameBytes + 1, '\0')};
  ExpectRefused(Parse(parts), ErrorCode::kBadMessage, "frame 1");
}

TEST(SessionGateTest, OrderFreshnessAndSessions) {
  SessionGate gate;
  Header h;
  h.session = "a";
  h.type = MessageType::kHeartbeat;
  h.seq = 1;
  ExpectRefused(gate.Admit(h, 0.0), ErrorCode::kNoSession, "send hello first");
  h.type = MessageType::kHello;
  EXPECT_FALSE(gate.Admit(h, 0.0));
  h.type = MessageType::kHeartbeat;
  ExpectRefused(gate.Admit(h, 0.0), ErrorCode::kStaleSeq, "seq 1 is not above the last, 1");  // replayed
  h.seq = 2;
  EXPECT_FALSE(gate.Admit(h, 0.0));
  h.seq = 3;
  h.t_s = 10.0;
  h.ttl_s = 0.2;
  ExpectRefused(gate.Admit(h, 10.5), ErrorCode::kExpired, "ttl 0.200");
  EXPECT_FALSE(gate.Admit(h, 10.1));  // the expired one was not admitted: seq 3 is still new
  h.session = "b";
  h.seq = 4;
  ExpectRefused(gate.Admit(h, 10.1), ErrorCode::kNoSession, "not the open one");
  // A new hello opens a new session, with its own order.
  h.type = MessageType::kHello;
  h.seq = 0;
  EXPECT_FALSE(gate.Admit(h, 10.1));
  EXPECT_EQ(gate.session(), "b");
}

RobotDescription TwoJoints() {
  RobotDescription r;
  r.name = "test";
  r.joints = {{"joint_lift", 0.0, 1.1, 0.1}, {"joint_wrist_yaw", -1.75, 4.0, 0.5}};
  return r;
}

TEST(TrajectoryTest, AValidTrajectoryRoundTrips) {
  const json j = {{"joints", {"joint_lift", "joint_wrist_yaw"}},
                  {"points", {{{"t", 0.0}, {"q", {0.5, 0.0}}}, {{"t", 1.0}, {"q", {0.55, 0.4}}}}}};
  JointTrajectory t;
  const auto r = ParseTrajectory(j, TwoJoints(), &t);
  ASSERT_FALSE(r) << r->message;
  ASSERT_EQ(t.points.size(), 2u);
  EXPECT_EQ(ToJson(t), j);
}

TEST(TrajectoryTest, LimitsAreRefusedNeverClipped) {
  const RobotDescription robot = TwoJoints();
  JointTrajectory t;
  json j = {{"joints", {"joint_lift"}}, {"points", {{{"t", 0.0}, {"q", {1.2}}}}}};
  ExpectRefused(ParseTrajectory(j, robot, &t), ErrorCode::kOutOfRange, "points[0] joint_lift: 1.2 outside [0, 1.1]");
  j = {{"joints", {"joint_lift"}}, {"points", {{{"t", 0.0}, {"q", {0.5}}}, {{"t", 0.5}, {"q", {0.6}}}}}};
  ExpectRefused(ParseTrajectory(j, robot, &t), ErrorCode::kTooFast, "points[1] joint_lift: 0.2 per s");
  j = {{"joints", {"joint_arm"}}, {"points", {{{"t", 0.0}, {"q", {0.5}}}}}};
  ExpectRefused(ParseTrajectory(j, robot, &t), ErrorCode::kBadMessage, "no joint 'joint_arm'");
  j = {{"joints", {"joint_lift"}}, {"points", {{{"t", 1.0}, {"q", {0.5}}}, {{"t", 1.0}, {"q", {0.5}}}}}};
  ExpectRefused(ParseTrajectory(j, robot, &t), ErrorCode::kBadMessage, "points[1].t: must be above");
  j = {{"joints", {"joint_lift"}}, {"points", {{{"t", 0.0}, {"q", {0.5, 0.1}}}}}};
  ExpectRefused(ParseTrajectory(j, robot, &t), ErrorCode::kBadMessage, "2 positions for 1 joints");
  j = {{"joints", {"joint_lift", "joint_lift"}}, {"points", {{{"t", 0.0}, {"q", {0.5, 0.5}}}}}};
  ExpectRefused(ParseTrajectory(j, robot, &t), ErrorCode::kBadMessage, "named twice");
  j = {{"joints", {"joint_lift"}}, {"points", {{{"t", 0.0}, {"q", {"high"}}}}}};
  ExpectRefused(ParseTrajectory(j, robot, &t), ErrorCode::kBadMessage, "finite number");
}

TEST(MessagesTest, StateAndDescriptionRoundTrip) {
  RobotState s;
  s.t_s = 3.5;
  s.joints = {{"joint_lift", 0.6}};
  s.moving = true;
  s.homed = true;
  s.stop_reason = "watchdog";
  s.last_seq = 9;
  const RobotState back = RobotStateFromJson(ToJson(s));
  EXPECT_EQ(back.joints, s.joints);
  EXPECT_EQ(back.stop_reason, s.stop_reason);
  EXPECT_EQ(back.last_seq, 9);
  EXPECT_TRUE(back.moving);
  json bad = ToJson(s);
  bad["moving"] = "yes";
  EXPECT_THROW(RobotStateFromJson(bad), std::invalid_argument);

  const RobotDescription d = RobotDescriptionFromJson(ToJson(TwoJoints()));
  ASSERT_EQ(d.joints.size(), 2u);
  EXPECT_EQ(d.Find("joint_wrist_yaw")->max_speed, 0.5);
  json no_speed = ToJson(TwoJoints());
  no_speed["joints"][0].erase("max_speed");
  try {
    RobotDescriptionFromJson(no_speed);
    ADD_FAILURE() << "a joint without max_speed was read";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("robot.joints[0]: missing field 'max_speed'"), std::string::npos) << e.what();
  }
}

TEST(MessagesTest, RepliesCarryTheirRefusal) {
  EXPECT_FALSE(RefusalOf(ReplyOk(4, {{"accepted", true}})));
  const auto r = RefusalOf(ReplyRefused(4, {ErrorCode::kBusy, "a trajectory is running"}));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->code, ErrorCode::kBusy);
  EXPECT_EQ(r->message, "a trajectory is running");
  ExpectRefused(RefusalOf(json::array()), ErrorCode::kBadMessage, "boolean 'ok'");
  for (ErrorCode c : {ErrorCode::kBadMessage, ErrorCode::kBadVersion, ErrorCode::kNoSession, ErrorCode::kStaleSeq,
                      ErrorCode::kExpired, ErrorCode::kNotHomed, ErrorCode::kRunstopped, ErrorCode::kOutOfRange,
                      ErrorCode::kTooFast, ErrorCode::kBusy}) {
    EXPECT_EQ(ParseErrorCode(ToString(c)), c);
  }
}

}  // namespace
}  // namespace whirl::link
