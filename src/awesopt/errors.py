"""The exceptions and warnings a user of awesopt can meet, in one place.

:class:`InputError` and its subclasses are user mistakes (a bad configuration value, a malformed
data file, an impossible option): the command line prints their one-line message and exits with
status 2, never a traceback. :class:`AwesoptWarning` marks a result that is computed but may not be
what the user meant (for example a power column whose magnitude does not fit its declared unit).
"""


class InputError(ValueError):
    """An invalid input, named with its value and what is allowed."""


class ConfigError(InputError):
    """An invalid configuration value, naming the field, the value and what is allowed."""


class DataError(InputError):
    """A data file (power curve, wind measurements) that cannot be used as it is."""


class AwesoptWarning(UserWarning):
    """A computed result that may not be what the user meant."""


def read_user_text(path, what: str, error: type[InputError], kind: str) -> str:
    """The text of a user's file, UTF-8 (a byte-order mark is allowed).

    Parameters
    ----------
    path : path
        The file.
    what : str
        What the file holds, for the message ("the configuration", "the power curve", ...).
    error : type
        The :class:`InputError` subclass to raise when the file is missing, unreadable, not a
        regular file, too large for its kind or not UTF-8 text.
    kind : str
        Its kind, a key of :data:`awesopt.files.SIZE_LIMITS` (its size limit).
    """
    from pathlib import Path

    from awesopt.files import NotARegularFile, read_regular

    path = Path(path)
    try:
        data = read_regular(path, kind)
    except NotARegularFile as exc:
        raise error(f"{path}: {exc.strerror}, expected a file with {what}") from None
    except OSError as exc:
        raise error(f"{path}: cannot read {what} ({exc.strerror})") from None
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise error(f"{path}: {what} is not UTF-8 text (byte 0x{data[exc.start]:02x} at offset "
                    f"{exc.start}); save the file as UTF-8") from None
