"""One module per groundstation subcommand family; each has ``register(subparsers)``.

A registered parser sets ``func`` (called with the parsed namespace, returns the exit status).
"""

COMMAND_MODULES = ("mission", "flight", "vehicle", "params", "record", "log")
