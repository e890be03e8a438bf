#include "whirl/link/protocol.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <utility>

#include "refusal.h"

namespace whirl::link {
namespace {

using nlohmann::json;

constexpr std::array<std::pair<ErrorCode, const char*>, 11> kErrorCodes = {{
    {ErrorCode::kBadMessage, "bad_message"},
    {ErrorCode::kBadVersion, "bad_version"},
    {ErrorCode::kNoSession, "no_session"},
    {ErrorCode::kStaleSeq, "stale_seq"},
    {ErrorCode::kExpired, "expired"},
    {ErrorCode::kNotHomed, "not_homed"},
    {ErrorCode::kRunstopped, "runstopped"},
    {ErrorCode::kOutOfRange, "out_of_range"},
    {ErrorCode::kTooFast, "too_fast"},
    {ErrorCode::kBusy, "busy"},
    {ErrorCode::kBadStart, "bad_start"},
}};

constexpr std::array<std::pair<MessageType, const char*>, 7> kTypes = {{
    {MessageType::kHello, "hello"},
    {MessageType::kHeartbeat, "heartbeat"},
    {MessageType::kExecute, "execute"},
    {MessageType::kResult, "result"},
    {MessageType::kCapture, "capture"},
    {MessageType::kStop, "stop"},
    {MessageType::kBye, "bye"},
}};

using internal::Bad;

// A finite number at `key` of `j` (an object), or a refusal naming `where.key`.
std::optional<Refusal> ReadNumber(const json& j, const char* key, const std::string& where, double* out) {
  const auto it = j.find(key);
  if (it == j.end()) return Bad(where + key + ": missing");
  if (!it->is_number()) return Bad(where + key + ": must be a number");
  const double v = it->get<double>();
  if (!std::isfinite(v)) return Bad(where + key + ": must be finite");
  *out = v;
  return std::nullopt;
}

std::optional<Refusal> ReadInteger(const json& j, const char* key, std::int64_t* out) {
  const auto it = j.find(key);
  if (it == j.end()) return Bad(std::string(key) + ": missing");
  if (!it->is_number_integer()) return Bad(std::string(key) + ": must be an integer");
  *out = it->get<std::int64_t>();
  return std::nullopt;
}

std::optional<Refusal> ReadOptionalNumber(const json& j, const char* key, std::optional<double>* out) {
  if (!j.contains(key)) return std::nullopt;
  double v = 0;
  if (auto r = ReadNumber(j, key, "", &v)) return r;
  *out = v;
  return std::nullopt;
}

std::optional<Refusal> ReadHeader(const json& j, Header* h) {
  if (!j.is_object()) return Bad("header: must be a JSON object");
  std::int64_t v = 0;
  if (auto r = ReadInteger(j, "v", &v)) return r;
  if (v != kProtocolVersion) {
    return Refusal{ErrorCode::kBadVersion, "v: " + std::to_string(v) + ", this robot speaks version " +
                                               std::to_string(kProtocolVersion)};
  }
  h->version = static_cast<int>(v);
  const auto type = j.find("type");
  if (type == j.end() || !type->is_string()) return Bad("type: missing or not a string");
  const auto parsed = ParseMessageType(type->get<std::string>());
  if (!parsed) return Bad("type: unknown type '" + type->get<std::string>() + "'");
  h->type = *parsed;
  const auto session = j.find("session");
  if (session == j.end() || !session->is_string() || session->get<std::string>().empty()) {
    return Bad("session: missing or not a non-empty string");
  }
  h->session = session->get<std::string>();
  if (auto r = ReadInteger(j, "seq", &h->seq)) return r;
  if (h->seq < 0) return Bad("seq: must be >= 0");
  if (auto r = ReadOptionalNumber(j, "t", &h->t_s)) return r;
  if (auto r = ReadOptionalNumber(j, "ttl_s", &h->ttl_s)) return r;
  if (h->ttl_s && *h->ttl_s <= 0) return Bad("ttl_s: must be > 0");
  std::int64_t frames = 0;
  if (j.contains("frames")) {
    if (auto r = ReadInteger(j, "frames", &frames)) return r;
    if (frames < 0 || frames > kMaxFrames) return Bad("frames: must be in 0.." + std::to_string(kMaxFrames));
  }
  h->frames = static_cast<int>(frames);
  h->fields = j;
  return std::nullopt;
}

}  // namespace

const char* ToString(ErrorCode code) {
  for (const auto& [c, s] : kErrorCodes) {
    if (c == code) return s;
  }
  return "bad_message";
}

std::optional<ErrorCode> ParseErrorCode(std::string_view text) {
  for (const auto& [c, s] : kErrorCodes) {
    if (text == s) return c;
  }
  return std::nullopt;
}

const char* ToString(MessageType type) {
  for (const auto& [t, s] : kTypes) {
    if (t == type) return s;
  }
  return "heartbeat";
}

std::optional<MessageType> ParseMessageType(std::string_view text) {
  for (const auto& [t, s] : kTypes) {
    if (text == s) return t;
  }
  return std::nullopt;
}

std::optional<Refusal> ParseRequest(const std::vector<std::string_view>& parts, Request* out) {
  if (parts.empty()) return Bad("empty message");
  if (parts.size() > static_cast<std::size_t>(kMaxFrames) + 1) return Bad("too many frames");
  if (parts[0].size() > kMaxHeaderBytes) {
    return Bad("header: " + std::to_string(parts[0].size()) + " bytes, above the limit of " +
               std::to_string(kMaxHeaderBytes));
  }
  for (std::size_t i = 1; i < parts.size(); ++i) {
    if (parts[i].size() > kMaxFrameBytes) {
      return Bad("frame " + std::to_string(i) + ": " + std::to_string(parts[i].size()) +
                 " bytes, above the limit of " + std::to_string(kMaxFrameBytes));
    }
  }
  // Without exceptions: a parse error (including a number out of double's range) is a discarded value.
  const json j = json::parse(parts[0].begin(), parts[0].end(), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return Bad("header: not valid JSON");
  Header h;
  if (auto r = ReadHeader(j, &h)) return r;
  if (static_cast<std::size_t>(h.frames) != parts.size() - 1) {
    return Bad("frames: the header lists " + std::to_string(h.frames) + " binary frames, the message has " +
               std::to_string(parts.size() - 1));
  }
  out->header = std::move(h);
  out->frames.clear();
  for (std::size_t i = 1; i < parts.size(); ++i) out->frames.emplace_back(parts[i]);
  return std::nullopt;
}

json MakeHeader(const std::string& session, std::int64_t seq, MessageType type, json fields) {
  json h = json::object();
  h["v"] = kProtocolVersion;
  h["session"] = session;
  h["seq"] = seq;
  h["type"] = ToString(type);
  for (auto it = fields.begin(); it != fields.end(); ++it) h[it.key()] = it.value();
  return h;
}

json ReplyOk(std::int64_t seq, json fields) {
  json r = json::object();
  r["v"] = kProtocolVersion;
  r["seq"] = seq;
  r["ok"] = true;
  for (auto it = fields.begin(); it != fields.end(); ++it) r[it.key()] = it.value();
  return r;
}

json ReplyRefused(std::int64_t seq, const Refusal& refusal) {
  return {{"v", kProtocolVersion},
          {"seq", seq},
          {"ok", false},
          {"error", {{"code", ToString(refusal.code)}, {"message", refusal.message}}}};
}

std::optional<Refusal> RefusalOf(const json& reply) {
  if (!reply.is_object() || !reply.contains("ok") || !reply["ok"].is_boolean()) {
    return Bad("reply: not an object with a boolean 'ok'");
  }
  if (reply["ok"].get<bool>()) return std::nullopt;
  const json& e = reply.value("error", json());
  if (!e.is_object() || !e.contains("code") || !e["code"].is_string()) return Bad("reply: refusal without error.code");
  const auto code = ParseErrorCode(e["code"].get<std::string>());
  Refusal r;
  r.code = code.value_or(ErrorCode::kBadMessage);
  r.message = e.contains("message") && e["message"].is_string() ? e["message"].get<std::string>() : "";
  if (!code) r.message = "unknown error code '" + e["code"].get<std::string>() + "': " + r.message;
  return r;
}

std::optional<Refusal> SessionGate::Admit(const Header& header, double now_s) {
  // A hello with a new session name opens that session (and ends any other); every other request,
  // and a hello replayed within its own session, must keep the order.
  const bool new_session = header.type == MessageType::kHello && (!open_ || header.session != session_);
  if (header.type != MessageType::kHello && (!open_ || header.session != session_)) {
    return Refusal{ErrorCode::kNoSession, open_ ? "session '" + header.session + "' is not the open one"
                                                : "no session: send hello first"};
  }
  if (!new_session && header.seq <= last_seq_) {
    return Refusal{ErrorCode::kStaleSeq, "seq " + std::to_string(header.seq) + " is not above the last, " +
                                             std::to_string(last_seq_)};
  }
  if (header.t_s && header.ttl_s && now_s - *header.t_s > *header.ttl_s) {
    char buf[128];
    std::snprintf(buf, sizeof(buf), "sent at t %.3f s with ttl %.3f s, received at %.3f s", *header.t_s,
                  *header.ttl_s, now_s);
    return Refusal{ErrorCode::kExpired, buf};
  }
  open_ = true;
  session_ = header.session;
  last_seq_ = header.seq;
  return std::nullopt;
}

}  // namespace whirl::link
