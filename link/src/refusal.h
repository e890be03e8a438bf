#pragma once
// Private to link/src: the refusal every malformed message gets.

#include <string>
#include <utility>

#include "whirl/link/protocol.h"

namespace whirl::link::internal {

inline Refusal Bad(std::string message) { return {ErrorCode::kBadMessage, std::move(message)}; }

}  // namespace whirl::link::internal
