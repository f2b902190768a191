# A request to the safety manager, or from it to the robot controller, sent only as the payload of
# a cell_msgs/SafetyTelegram (safety/request_telegram, robot/request_telegram): a reset, a phase, a
# start, a stop or a request to enter.
# The answer is an event on safety/events (and the robot's status for the controller's reset).
Header header
uint8 RESET = 0               # safety manager: accepted only with the cell clear and every fault gone; controller: release Safe Stand Still
uint8 SET_PHASE = 1           # safety manager only: phase is one of SO, QA, AF, FP, MF
uint8 START = 2               # safety manager only: an operator's start at the panel (refused while latched); every rule still applies
uint8 STOP = 3                # safety manager only: stop motion (always granted; a start is needed to move again), e.g. the process layer on a failure
uint8 ENTER = 4               # safety manager only: an operator asks to enter (as the gesture's REQUEST_ENTER): refused unless the phase allows a person; SafeMove's limit on; opens no door
# SET_PHASE to AF or FP is refused unless every door is closed and the scanners see nobody inside.
uint8 request
string phase
uint32 id                     # the requester's number for it, repeated in the answering event
string source                 # who asks (operator panel, HMI user, tool), for the event log
