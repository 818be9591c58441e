"""Optional decomposition by a large language model behind an OpenAI-compatible chat endpoint.

Off by default: only `decompose_llm(text, url)` (or `python -m core decompose TEXT --llm URL`)
talks to a server, the one at `url` (a local llama.cpp / Ollama / vLLM server, say), with
`POST {url}/v1/chat/completions`, urllib only, proxies off, a timeout. The prompt follows the
papers (LGTM: task definition, output requirements, few-shot examples; KETA: attention to
sequence markers and repetitions); the examples are the rule decomposer's own output, so the LLM
is shown the vocabulary the model was trained on. The reply is normalised (part-name spellings,
missing parts -> idle, as LGTM's code does) and checked with validate_decomposition. Any
failure (connection, HTTP status, timeout, bad JSON, schema) warns (RuntimeWarning) and returns
the rules' decomposition, source "rules". Validation, the whole-motion summary and style
names are core.text.schema's, as for the rules.
"""
import http.client
import json
import os
import re
import urllib.error
import urllib.request
import warnings

from ..errors import MotionError
from ..skeleton import PARTS
from . import vocabulary as V
from .parser import decompose
from .schema import prompt_text, style_name, summary, validate_decomposition

DEFAULT_TIMEOUT = 30.0
MAX_REPLY_BYTES = 1 << 20
EXAMPLES = (
    "a person waves the right hand and then takes a few steps forward",
    "A tired man walks forward, then squats to pick something up with both hands",
    "a man kicks something with his left leg",
)

TASK = (
    "You are a highly specialized assistant that decomposes a description of human motion "
    "into what each body part does, in time order. Split the motion into periods at sequence "
    "markers such as 'then', 'after that', 'before', 'finally'; actions joined by 'while' or "
    "'as' happen in the same period; repetitions ('twice', 'again', 'three times') stay in "
    "their period and make it longer. 'Left' and 'right' are the person's own sides: never "
    "move the other side's limb.")
REQUIREMENTS = (
    "Answer with one JSON object only, no explanations, with the keys: "
    "\"style\" (how the person moves: one of {styles}, or null), "
    "\"parts\" (the whole motion) and \"periods\" (a list of {{\"text\", \"weight\", "
    "\"parts\"}}, where weight is the relative duration, 1.0 for about two seconds). Every "
    "\"parts\" object has exactly the keys {parts}. Each value is a short phrase starting "
    "with a verb (\"waves the right hand\", \"walks forward\"); a part that does nothing says "
    "so with its idle phrase: {idle}. Hands belong to the arms, feet to the legs, hips to the "
    "torso; the trajectory is where the whole body goes (moves forward, turns left, stays in "
    "place).")


def chat_url(url):
    """The chat-completions address of a server given as base, /v1 or full endpoint URL."""
    url = url.strip().rstrip("/")
    if not re.match(r"^https?://[^/\s]+", url):
        raise MotionError(f"--llm: '{url}' is not an http:// or https:// address")
    if url.endswith("/chat/completions"):
        return url
    if url.endswith("/v1"):
        return url + "/chat/completions"
    return url + "/v1/chat/completions"


def _example_json(text):
    d = decompose(text)
    return json.dumps({k: d[k] for k in ("style", "parts", "periods")}, ensure_ascii=False)


def build_messages(text, style=None):
    """The chat messages: system (task, requirements, examples), then the text."""
    system = "\n\n".join([
        TASK,
        REQUIREMENTS.format(styles=", ".join(f'"{s}"' for s in V.STYLES),
                            parts=", ".join(f'"{p}"' for p in PARTS),
                            idle="; ".join(f"{p}: \"{V.IDLE[p]}\"" for p in PARTS)),
        "Examples:\n" + "\n".join(f"Text: {t}\nJSON: {_example_json(t)}" for t in EXAMPLES),
    ])
    user = f"Text: {text}" + (f"\nStyle: {style}" if style else "") + "\nJSON:"
    return [{"role": "system", "content": system}, {"role": "user", "content": user}]


def _extract_json(content):
    """The JSON object in a chat reply (code fences and <think> blocks allowed around it)."""
    content = re.sub(r"<think>.*?</think>", "", content, flags=re.S)
    start, end = content.find("{"), content.rfind("}")
    if start < 0 or end < start:
        raise MotionError("LLM reply holds no JSON object")
    try:
        return json.loads(content[start:end + 1])
    except json.JSONDecodeError as e:
        raise MotionError(f"LLM reply is not valid JSON ({e.msg} at char {e.pos})") from None


def _part_key(key):
    return re.sub(r"[\s\-]+", "_", str(key).strip().lower())


def _normalise_parts(parts, where):
    """Part-name spellings -> contract keys; missing or empty parts -> their idle text."""
    if parts is None:
        parts = {}
    if not isinstance(parts, dict):
        raise MotionError(f"LLM reply: {where} is not an object")
    out = dict(V.IDLE)
    for key, value in parts.items():
        k = _part_key(key)
        if k not in out:
            raise MotionError(f"LLM reply: {where}: unknown part '{key}'")
        if isinstance(value, dict):  # LGTM's {"action": ..., "text": ...}
            value = value.get("text") or value.get("action")
        if isinstance(value, str) and value.strip() and value.strip().lower() not in (
                "idle", "does nothing", "dose nothing", "none", "nothing"):
            out[k] = " ".join(value.split())
    return out


def parse_reply(reply, text, style=None):
    """The contract decomposition from a chat-completions reply (dict); MotionError if bad."""
    try:
        content = reply["choices"][0]["message"]["content"]
    except (KeyError, IndexError, TypeError):
        raise MotionError("LLM reply has no choices[0].message.content") from None
    if not isinstance(content, str):
        raise MotionError("LLM reply content is not text")
    d = _extract_json(content)
    if not isinstance(d, dict):
        raise MotionError("LLM reply JSON is not an object")
    periods = d.get("periods")
    if periods is None:
        periods = [{"text": text, "weight": 1.0, "parts": d.get("parts")}]
    if not isinstance(periods, list) or not periods:
        raise MotionError("LLM reply: 'periods' is not a non-empty list")
    out_periods = []
    for k, p in enumerate(periods):
        if not isinstance(p, dict):
            raise MotionError(f"LLM reply: periods[{k}] is not an object")
        weight = p.get("weight", 1.0)
        try:
            weight = float(weight)
        except (TypeError, ValueError):
            raise MotionError(f"LLM reply: periods[{k}].weight is not a number") from None
        out_periods.append({"text": str(p.get("text") or ""), "weight": weight,
                            "parts": _normalise_parts(p.get("parts"), f"periods[{k}].parts")})
    if d.get("parts") is not None:
        parts = _normalise_parts(d.get("parts"), "parts")
    else:
        parts = summary(out_periods)         # the same whole-motion rule as the decomposer
    llm_style = d.get("style")
    if isinstance(llm_style, str) and llm_style.strip().lower() in ("", "null", "none"):
        llm_style = None
    if llm_style is not None and not isinstance(llm_style, str):
        raise MotionError("LLM reply: 'style' is not a string or null")
    out = {"text": prompt_text(text),
           "style": style_name(style) if style is not None else style_name(llm_style),
           "parts": parts, "periods": out_periods, "source": "llm"}
    return validate_decomposition(out, "LLM reply")


def request_decomposition(text, url, style=None, model=None, timeout=DEFAULT_TIMEOUT):
    """Ask the server; return the validated decomposition or raise MotionError."""
    body = json.dumps({
        "model": model or os.environ.get("MOTION_LLM_MODEL", "local"),
        "messages": build_messages(text, style), "temperature": 0, "stream": False,
    }).encode("utf-8")
    request = urllib.request.Request(chat_url(url), data=body, method="POST",
                                     headers={"Content-Type": "application/json"})
    opener = urllib.request.build_opener(urllib.request.ProxyHandler({}))  # the URL itself only
    try:
        with opener.open(request, timeout=timeout) as response:
            raw = response.read(MAX_REPLY_BYTES + 1)
    except urllib.error.HTTPError as e:
        raise MotionError(f"LLM server answered HTTP {e.code}") from None
    except (urllib.error.URLError, OSError, ValueError, http.client.HTTPException) as e:
        reason = getattr(e, "reason", e)
        raise MotionError(f"LLM server not reachable ({reason})") from None
    if len(raw) > MAX_REPLY_BYTES:
        raise MotionError("LLM reply is over 1 MiB")
    try:
        reply = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError):
        raise MotionError("LLM server reply is not JSON") from None
    return parse_reply(reply, text, style)


def decompose_llm(text, url, style=None, model=None, timeout=DEFAULT_TIMEOUT):
    """The LLM's decomposition, or on any failure the rules' one with a RuntimeWarning."""
    prompt_text(text)                   # MotionError unless a string
    try:
        return request_decomposition(text, url, style=style, model=model, timeout=timeout)
    except MotionError as e:
        warnings.warn(f"LLM decomposition failed: {e}; using the rules", RuntimeWarning,
                      stacklevel=2)
    return decompose(text, style=style)
