#pragma once
// pkm's commands use the stack's client library (services/stack_client, namespace
// pkm::stack_client: the operator / trajectory client, the topic monitor, the readiness check,
// the topic table and JSON) by its names, as their own.

#include "dds_message_json.hpp"

namespace pkm::cli {
using namespace ::pkm::stack_client;  // NOLINT(google-build-using-namespace)
// The samples' toJson beside cli_common.hpp's (matrices): overloads, not hidden by them.
using ::pkm::stack_client::toJson;
}  // namespace pkm::cli
