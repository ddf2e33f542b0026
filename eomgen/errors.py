"""Error types that reach the user: each names the file, the element and what was expected."""


def one_line(text: str) -> str:
    """``text`` with every non-printable character (newline, control, bidi override) written as an escape, so an
    error message naming untrusted input stays one line."""
    if text.isprintable():
        return text
    return "".join(ch if ch.isprintable() else ascii(ch)[1:-1] for ch in text)


def install_extra(extra: str) -> str:
    """How to install an optional extra of eomgen, the way the README does (eomgen is installed from its source
    folder, not from a package index): ``pip install -e ".[plot]"``."""
    return f'pip install -e ".[{extra}]" (in the eomgen source folder)'


class EomgenError(Exception):
    """Base class of every error eomgen reports to the user (the CLI prints it without a traceback)."""


class RobotFileError(EomgenError):
    """A robot description is malformed: the message names the file, the link and the field."""

    def __init__(self, path, message, link=None, field=None):
        self.path = str(path)
        self.link = link
        self.field = field
        where = [self.path]
        if link is not None:
            where.append(link)
        if field is not None:
            where.append(f"field '{field}'")
        super().__init__(one_line(f"{': '.join(where)}: {message}"))


class ExpressionError(EomgenError):
    """An expression string in a robot file is not in the allowed grammar."""


class EomgenWarning(UserWarning):
    """Something the user should know but that does not stop the run (the CLI prints it as one line)."""


class ConversionError(EomgenError):
    """A robot cannot be written in the requested description format; the message names the joint."""
