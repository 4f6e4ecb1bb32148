"""Usage errors (unknown command or option, a value click cannot convert) as one line in the
project's message style, ``NAME = VALUE: RULE`` (see :mod:`regensus.checks`).

Click raises these before a command runs and words them its own way ("Invalid value for
'--model': 'x' is not one of ..."); :func:`usage_line` rewords them so every error a user
can cause reads alike. The raw value of a bad option is recovered by parsing the command's
arguments again, which :class:`Group` keeps for the purpose.
"""

from __future__ import annotations

import re

import click

from regensus import checks

__all__ = ["NOT_GIVEN", "Group", "message", "usage_line"]

#: What ``VALUE`` reads when the user gave none.
NOT_GIVEN = "(not given)"

_ARGS_KEY = "regensus.command_args"  # in click's context meta, shared by parent and child
_EXTRA_ARGS = re.compile(r"unexpected extra arguments? \((.*)\)")


def message(name: str, shown_value: str, rule: str) -> str:
    """``NAME = VALUE: RULE`` with `shown_value` already rendered.

    Parameters
    ----------
    name : str
        Option, argument or command the value belongs to.
    shown_value : str
        The value as it should appear (e.g. ``checks.format_value(value)`` or
        :data:`NOT_GIVEN`).
    rule : str
        What a valid value looks like, starting with a verb.

    Returns
    -------
    str
    """
    return f"{name} = {shown_value}: {rule}"


class Group(click.Group):
    """A click group that names an unknown command in the message style and remembers the
    arguments it passes to the command (for :func:`usage_line`)."""

    def resolve_command(self, ctx, args):
        """Find the command `args` start with.

        Parameters
        ----------
        ctx : click.Context
            The group's context.
        args : list of str
            The arguments after the group's options, the command name first.

        Returns
        -------
        tuple
            ``(name, command, remaining arguments)`` as :meth:`click.Group.resolve_command`.
        """
        name = args[0] if args else ""
        if (name and not name.startswith("-") and not ctx.resilient_parsing
                and self.get_command(ctx, name) is None):
            rule = f"must be one of {', '.join(self.list_commands(ctx))}"
            raise click.UsageError(message("command", checks.format_value(name), rule), ctx)
        cmd_name, command, rest = super().resolve_command(ctx, args)
        ctx.meta[_ARGS_KEY] = list(rest)
        if command is not None and not ctx.resilient_parsing:
            _refuse_repeated_options(command, rest, ctx)
        return cmd_name, command, rest


def _refuse_repeated_options(command: click.Command, args: list, ctx) -> None:
    """Refuse an option that takes one value given twice (click keeps the last in silence:
    ``--speed 1 --speed 2`` ran at 2 m/s)."""
    single = {opt: param for param in command.params if isinstance(param, click.Option)
              and not param.multiple and not param.is_flag and param.nargs == 1
              for opt in param.opts if opt.startswith("--")}
    seen: dict = {}
    tokens = iter(args)
    for token in tokens:
        if token == "--":
            break
        name, equals, value = token.partition("=")
        if name not in single:
            continue
        if not equals:
            value = next(tokens, "")
        seen.setdefault(single[name], []).append(value)
    for param, values in seen.items():
        if len(values) > 1:
            # ctx None: the message points at the command's --help, not the group's.
            raise click.UsageError(message(_name(param), checks.format_value(values),
                                           "must be given at most once"))


def _name(param) -> str:
    if isinstance(param, click.Option):
        long = [opt for opt in param.opts if opt.startswith("--")]
        return (long or param.opts)[0]
    return param.name


def _range_rule(kind: str, t) -> str:
    low = None if t.min is None else f"{'>' if t.min_open else '>='} {t.min}"
    high = None if t.max is None else f"{'<' if t.max_open else '<='} {t.max}"
    if low and high and not (t.min_open or t.max_open):
        return f"must be {kind} from {t.min} to {t.max}"
    return f"must be {kind} " + " and ".join(b for b in (low, high) if b)


def _type_rule(t) -> str | None:
    """What a valid value of click type `t` looks like; None for a type without a rule."""
    if isinstance(t, click.Choice):
        suffix = "" if t.case_sensitive else " (case-insensitive)"
        return f"must be one of {', '.join(str(c) for c in t.choices)}{suffix}"
    if isinstance(t, click.IntRange):
        return _range_rule("an integer", t)
    if isinstance(t, click.FloatRange):
        return _range_rule("a number", t)
    if isinstance(t, click.types.IntParamType):
        return "must be an integer"
    if isinstance(t, click.types.FloatParamType):
        return "must be a number"
    return None


def _raw_value(exc: click.BadParameter):
    """The text the user gave for ``exc.param``, or None when it cannot be recovered."""
    ctx, param = exc.ctx, exc.param
    args = ctx.meta.get(_ARGS_KEY) if ctx is not None else None
    if args is None:
        return None
    try:
        opts, _, _ = ctx.command.make_parser(ctx).parse_args(list(args))
    except click.UsageError:
        return None
    value = opts.get(param.name)
    if isinstance(value, (list, tuple)):  # nargs=-1 or multiple: name the item that fails
        for item in value:
            try:
                param.type.convert(item, param, ctx)
            except click.BadParameter:
                return item
        return None
    return value


def _bad_parameter_line(exc: click.BadParameter) -> str:
    name = _name(exc.param)
    if isinstance(exc, click.MissingParameter):
        return message(name, NOT_GIVEN, "must be given")
    value = _raw_value(exc)
    shown = "?" if value is None else checks.format_value(value)
    rule = _type_rule(exc.param.type) or _path_rule(exc) or exc.message
    return message(name, shown, rule)


#: click's words for a path it refuses, and the rule each one breaks.
_PATH_RULES = (
    ("is a directory", "must be a file (it is a directory)"),
    ("is a file", "must be a directory (it is a file)"),
    ("does not exist", "must exist"),
    ("is not readable", "must be readable"),
    ("is not writable", "must be writable"),
)


def _path_rule(exc: click.BadParameter) -> str | None:
    """The rule a value of a :class:`click.Path` option broke; None for another type."""
    if not isinstance(exc.param.type, click.Path):
        return None
    for words, rule in _PATH_RULES:
        if words in exc.message:
            return rule
    return None


def usage_line(exc: click.UsageError, command_path: str = "regensus") -> str:
    """The one-line message of a click usage error, in the ``NAME = VALUE: RULE`` style.

    Parameters
    ----------
    exc : click.UsageError
        What click raised while parsing the command line.
    command_path : str, optional
        The command the user ran (``"regensus freq"``), for errors click raises without a
        context (an option missing its value); default ``"regensus"``.

    Returns
    -------
    str
        The message (without the ``regensus: error:`` prefix) and a pointer to the
        command's ``--help``. Errors of a kind not recognised keep click's wording.
    """
    ctx = exc.ctx
    command = ctx.command_path if ctx is not None else command_path
    text = exc.format_message()
    if isinstance(exc, click.BadParameter) and exc.param is not None:
        text = _bad_parameter_line(exc)
    elif isinstance(exc, click.NoSuchOption):
        text = message("option", checks.format_value(exc.option_name),
                       f"must be an option of '{command}'")
        if exc.possibilities:
            text += f"; did you mean {' or '.join(exc.possibilities)}?"
    elif isinstance(exc, click.BadOptionUsage) and "requires" in text:
        text = message(exc.option_name, NOT_GIVEN, "must be followed by a value")
    elif isinstance(exc, click.BadOptionUsage) and "does not take a value" in text:
        text = message(exc.option_name, "(a value)", "must be given without a value (a flag)")
    elif (extra := _EXTRA_ARGS.search(text)) is not None:
        text = message("argument", checks.format_value(extra.group(1)),
                       f"must not be given ('{command}' takes no further arguments)")
    return f"{text} (see '{command} --help')"
