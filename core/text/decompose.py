"""Text -> body-part texts and periods (CONTRACT.md section 4), and `python -m core decompose`.

    from core.text.decompose import decompose, validate_decomposition
    d = decompose("a tired man walks forward, then waves", style=None)   # the contract JSON
    validate_decomposition(d)                                           # MotionError if bad

The pieces, each readable on its own: core.text.tokens (normalising, tokens, the lexicon),
core.text.parser (the rules), core.text.schema (the JSON: limits, validation, summary, style
names), core.text.llm (the optional LLM path). This module is their front door and the CLI.
"""
import json

from ..errors import MotionError
from ..skeleton import PARTS
from .parser import decompose
from .schema import MAX_PERIODS, WEIGHT_RANGE, require_text, validate_decomposition
from .tokens import MAX_CHARS

__all__ = ["decompose", "validate_decomposition", "format_table", "MAX_CHARS", "MAX_PERIODS",
           "WEIGHT_RANGE"]


# ---------------------------------------------------------------- command line

def cli_arguments(parser):
    parser.add_argument("text", help="the motion description, e.g. \"a man waves, then walks\"")
    parser.add_argument("--json", action="store_true", help="print the contract JSON")
    parser.add_argument("--style", default=None, help="style to use instead of the text's")
    parser.add_argument("--llm", metavar="URL", default=None,
                        help="OpenAI-compatible server (e.g. http://127.0.0.1:8080); falls "
                             "back to the rules on any failure. Off by default")
    parser.add_argument("--llm-model", default=None,
                        help="model name sent to the LLM server (default: $MOTION_LLM_MODEL "
                             "or \"local\")")
    parser.add_argument("--llm-timeout", type=float, default=None,
                        help="seconds to wait for the LLM server (default 30)")


def cli_run(args):
    require_text(args.text)             # an empty prompt is bad input (CONTRACT.md section 6)
    if args.llm is not None:
        from .llm import DEFAULT_TIMEOUT, chat_url, decompose_llm
        chat_url(args.llm)              # a bad address is the user's error, not a fallback
        timeout = DEFAULT_TIMEOUT if args.llm_timeout is None else args.llm_timeout
        if not timeout > 0:
            raise MotionError(f"--llm-timeout must be a positive number of seconds, got {timeout}")
        d = decompose_llm(args.text, args.llm, style=args.style, model=args.llm_model,
                          timeout=timeout)
    else:
        d = decompose(args.text, style=args.style)
    if args.json:
        print(json.dumps(d, indent=2, ensure_ascii=False))
    else:
        print(format_table(d))
    return 0


def format_table(d):
    """A readable table: the style, then one column per period, one row per part."""
    lines = [f"text:   {d['text']}", f"style:  {d['style'] or '-'}   (source: {d['source']})"]
    cols = [("whole motion", d["parts"])] + [
        (f"{k + 1}. {p['text']} (x{p['weight']:g})", p["parts"])
        for k, p in enumerate(d["periods"])]
    width = 10
    for title, parts in cols:
        lines.append("")
        lines.append(title)
        for p in PARTS:
            lines.append(f"  {p:<{width}} {parts[p]}")
    return "\n".join(lines)
