"""Options as the job file writes them: a dict and keyword arguments merged
into one section's mapping, sent to the C++ schema as JSON (JSON is YAML), so
`standoff="5 mm"`, `standoff=0.005` and a job file's `standoff: 5 mm` are
decoded by the same code and a bad one names the same dotted field."""

import json
import os
from collections.abc import Mapping

import numpy as np

from . import _nde5d


def _plain(value):
    """A value JSON can hold: numpy arrays and scalars, paths."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    raise TypeError(type(value).__name__)


def _option_error(field, message):
    error = _nde5d.OptionError(f"{field}: {message}")
    error.field = field
    return error


def merged(section, options, keys):
    """One section's options: `options` (a mapping or None) updated by `keys`."""
    out = {}
    if options is not None:
        if not isinstance(options, Mapping):
            raise _option_error(section, f"expected a mapping of options, got {type(options).__name__}")
        out.update(options)
    out.update(keys)
    return out


def to_json(section, mapping):
    """A mapping of options (or a whole job) as JSON text for the C++ schema."""
    parts = []
    for key, value in mapping.items():
        if not isinstance(key, str):
            raise _option_error(section, f"option names are strings, got {key!r}")
        try:
            text = json.dumps(value, default=_plain, allow_nan=False)
        except TypeError as e:
            raise _option_error(f"{section}.{key}" if section else key,
                                f"cannot be given as a {e}") from None
        except ValueError:
            raise _option_error(f"{section}.{key}" if section else key,
                                "is not finite") from None
        parts.append(f"{json.dumps(key)}: {text}")
    return "{" + ", ".join(parts) + "}"


def section_json(section, options, keys):
    return to_json(section, merged(section, options, keys))


def length_text(value, field):
    """A length as the schema reads it: metres, or a string with units."""
    if isinstance(value, str):
        return value
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise _option_error(field, f"expected a length, got {value!r}") from None
    return repr(number)
