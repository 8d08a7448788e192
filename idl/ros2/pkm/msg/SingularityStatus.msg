# pkm/singularity (rt/pkm/singularity): supervisor -> monitors, 100 Hz. The CDR of
# pkm::msg::SingularityStatus (idl/pkm_msgs.idl).

CycleStamp stamp
float64 sigma_min
float64 condition
float64 sigma_warn
float64 sigma_hold
bool warning
bool hold
