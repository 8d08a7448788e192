# pkm::msg::CycleStamp of idl/pkm_msgs.idl: every cyclic sample carries the cycle counter and
# time stamp of the joint_state it derives from (the gateway is the clock).

uint64 cycle
int64 time_ns  # gateway clock (CLOCK_MONOTONIC, or simulated time in lock-step)
