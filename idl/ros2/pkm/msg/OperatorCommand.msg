# pkm/operator_command (rt/pkm/operator_command): CLI -> supervisor, gateway. The CDR of
# pkm::msg::OperatorCommand (idl/pkm_msgs.idl).

# action values (IDL enum pkm::msg::OperatorAction: 32 bits on the wire)
uint32 OPERATOR_ENABLE=0
uint32 OPERATOR_DISABLE=1
uint32 OPERATOR_HOLD=2
uint32 OPERATOR_ESTOP=3
uint32 OPERATOR_RESET=4
uint32 OPERATOR_MARK_FAULTED=5
uint32 OPERATOR_CLEAR_FAULTED=6

uint64 sequence_number
uint32 action               # OPERATOR_*
int32 joint                 # for MARK_FAULTED / CLEAR_FAULTED
