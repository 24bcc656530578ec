"""Scene parameters: declared ranges, validation with clear messages, parameter files.

This is the first stage of the data flow (parameters → geometry → mesh → forms → solver →
results → figures); every later stage validates its inputs with the helpers here, so a bad value
fails the same way everywhere: a `ParameterError` naming the parameter, its value and the allowed
range, which the command-line entry points turn into exit code 2.
"""

from parameters.fields import check_field_types, checked_fields
from parameters.files import load_parameter_file, check_tables
from parameters.ranges import CoupledParameterError, ParameterError, Range, check, check_choice, check_positive_int, echo

__all__ = [
    "CoupledParameterError",
    "ParameterError",
    "Range",
    "check",
    "check_choice",
    "check_field_types",
    "checked_fields",
    "check_positive_int",
    "check_tables",
    "echo",
    "load_parameter_file",
]
