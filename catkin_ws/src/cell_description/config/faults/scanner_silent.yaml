# One laser scanner sends nothing: the scanners' channel cannot be trusted.
description: scanner_1 silent
faults: [{at: 4.0, type: scanner_silent, scanner: scanner_1}]
