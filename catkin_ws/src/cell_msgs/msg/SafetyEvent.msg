# One entry of the safety manager's event log: a state change, a command, a reset.
Header header
string from
string to
string cause
