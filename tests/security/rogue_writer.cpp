// pkm-rogue-writer: what a participant on the domain without credentials tries, from any host
// (tests/multihost/multihost.sh, case `secured`): a drive_command writer and an
// operator_command writer of its own (no DDS Security; $PKM_DDS_PEERS and the other pkm
// variables apply as for any pkm participant). It waits --seconds for a reader to match, then
// writes 20 drive_commands of 50 N m on every drive, their cycles from 900000000 on (no command
// of the stack has those: recognisable in drive_status), and 20 operator ENABLE commands. Prints
// one JSON line with the readers each writer matched and exits 0; the caller judges.
//   pkm-rogue-writer [--domain N] [--seconds S]

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "pkm/dds/endpoint.hpp"
#include "pkm/dds/participant.hpp"

int main(int argc, char** argv) {
  using namespace pkm;
  dds::ParticipantOptions o;
  o.name = "pkm-rogue-writer";
  double seconds = 3.0;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if ((arg == "--domain" || arg == "--seconds") && i + 1 < argc) {
      const std::string v = argv[++i];
      char* end = nullptr;
      const double x = std::strtod(v.c_str(), &end);
      if (*end != '\0' || x < 0) {
        std::fprintf(stderr, "pkm-rogue-writer: %s '%s' is not a number >= 0\n", arg.c_str(),
                     v.c_str());
        return 2;
      }
      if (arg == "--domain")
        o.domain = static_cast<int>(x);
      else
        seconds = x;
    } else {
      std::fprintf(stderr,
                   "pkm-rogue-writer: unknown argument '%s' (usage: pkm-rogue-writer "
                   "[--domain N] [--seconds S])\n",
                   arg.c_str());
      return 2;
    }
  }
  try {
    dds::Participant plain(o);
    dds::Writer<msg::DriveCommand> cmd(plain, dds::kDriveCommandTopic, "drive_command_writer");
    dds::Writer<msg::OperatorCommand> op(plain, dds::kOperatorCommandTopic,
                                         "operator_command_writer");
    const auto wait = std::chrono::milliseconds(static_cast<long>(seconds * 1000.0));
    const bool cmd_matched = cmd.waitForReaders(1, wait);
    const bool op_matched = op.waitForReaders(1, std::chrono::milliseconds(100));
    msg::OperatorCommand enable;
    enable.action(msg::OPERATOR_ENABLE);
    msg::DriveCommand c;
    c.joint({0, 1, 2});
    c.torque({50.0, 50.0, 50.0});
    for (unsigned i = 0; i < 20; ++i) {
      c.stamp().cycle(900'000'000u + i);
      cmd.write(c);
      enable.sequence_number(i + 1);
      op.write(enable);
    }
    std::printf("{\"drive_command_matched\": %s, \"operator_command_matched\": %s}\n",
                cmd_matched ? "true" : "false", op_matched ? "true" : "false");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pkm-rogue-writer: %s\n", e.what());
    return 1;
  }
  return 0;
}
