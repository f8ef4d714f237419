// The topics' enums as plain C++, for the service cores (which know no IDL);
// convert.hpp maps them to and from the IDL's.
#pragma once

namespace afeis::services {

// What a vehicle says of a program (vehicle/acks).
enum class AckKind { kAccepted, kRejected, kCompleted, kAborted, kFeedback };

// What a vehicle is doing (vehicle/status).
enum class VehicleMode { kIdle, kExecuting, kHolding, kFault };

}  // namespace afeis::services
