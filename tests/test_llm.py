"""The optional LLM decomposition, against a fake OpenAI-compatible server on 127.0.0.1."""
import json
import threading
import time
import warnings
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import pytest

from core.errors import MotionError
from core.paths import REPO_ROOT
from core.skeleton import PARTS
from core.text import vocabulary as V
from core.text.decompose import decompose, validate_decomposition
from core.text.llm import build_messages, chat_url, decompose_llm, parse_reply

TEXT = "a man waves his left hand, then walks forward"
GOOD = {
    "style": "tired",
    "parts": {"head": "looks ahead", "left_arm": "waves the left hand, then swings naturally"},
    "periods": [
        {"text": "waves his left hand", "weight": 1.0,
         "parts": {"left arm": "waves the left hand", "right_arm": "does nothing"}},
        {"text": "walks forward", "weight": "2",
         "parts": {"left_leg": "walks forward", "right_leg": {"action": "walk",
                                                             "text": "walks forward"},
                   "trajectory": "moves forward", "Left-Arm": "swings naturally"}},
    ],
}


def _chat(content):
    return {"choices": [{"message": {"role": "assistant", "content": content}}]}


class _Handler(BaseHTTPRequestHandler):
    # path -> (status, body bytes, delay seconds)
    routes = {}
    requests = []

    def do_POST(self):
        length = int(self.headers.get("Content-Length", 0))
        self.requests.append((self.path, json.loads(self.rfile.read(length))))
        status, body, delay = self.routes.get(self.path.split("/v1")[0], (404, b"", 0))
        time.sleep(delay)
        try:
            self.send_response(status)
            self.send_header("Content-Type", "application/json")
            self.send_header("Content-Length", str(len(body)))
            self.end_headers()
            self.wfile.write(body)
        except (BrokenPipeError, ConnectionResetError):
            pass

    def log_message(self, *args):
        pass


@pytest.fixture(scope="module")
def server():
    _Handler.routes = {
        "/good": (200, json.dumps(_chat(json.dumps(GOOD))).encode(), 0),
        "/fenced": (200, json.dumps(_chat("<think>hmm</think>```json\n" + json.dumps(GOOD)
                                          + "\n```")).encode(), 0),
        "/badjson": (200, json.dumps(_chat("{\"parts\": {\"head\": \"x\",}}")).encode(), 0),
        "/prose": (200, json.dumps(_chat("Sure! The head looks ahead.")).encode(), 0),
        "/notjson": (200, b"<html>oops</html>", 0),
        "/schema": (200, json.dumps(_chat(json.dumps(
            {"style": None, "periods": [{"text": "x", "weight": -1, "parts": {}}]}))).encode(),
                    0),
        "/badpart": (200, json.dumps(_chat(json.dumps(
            {"parts": {"tail": "wags"}, "periods": [{"text": "x", "parts": {}}]}))).encode(), 0),
        "/error": (500, b"{\"error\": \"boom\"}", 0),
        "/slow": (200, json.dumps(_chat(json.dumps(GOOD))).encode(), 2.0),
    }
    httpd = ThreadingHTTPServer(("127.0.0.1", 0), _Handler)
    httpd.daemon_threads = True
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{httpd.server_address[1]}"
    httpd.shutdown()
    httpd.server_close()


def test_good_reply_is_normalised_and_validated(server):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no fallback warning
        d = decompose_llm(TEXT, server + "/good", timeout=5)
    validate_decomposition(d)
    assert d["source"] == "llm" and d["style"] == "tired" and d["text"] == TEXT
    p0, p1 = d["periods"]
    assert p0["parts"]["left_arm"] == "waves the left hand"
    assert p0["parts"]["right_arm"] == V.IDLE["right_arm"]  # "does nothing" -> idle text
    assert p1["weight"] == 2.0 and p1["parts"]["right_leg"] == "walks forward"
    assert p1["parts"]["left_arm"] == "swings naturally"
    assert list(d["parts"]) == list(PARTS) and d["parts"]["torso"] == V.IDLE["torso"]
    path, body = _Handler.requests[-1]
    assert path == "/good/v1/chat/completions"
    assert body["messages"][-1]["content"].startswith("Text: " + TEXT)
    assert body["temperature"] == 0 and body["model"]


def test_fenced_reply_with_think_block(server):
    d = decompose_llm(TEXT, server + "/fenced/v1", timeout=5, style="old")
    assert d["source"] == "llm" and d["style"] == "elderly"  # the caller's style wins


@pytest.mark.parametrize("route,reason", [
    ("/badjson", "not valid JSON"), ("/prose", "no JSON object"), ("/notjson", "not JSON"),
    ("/schema", "weight"), ("/badpart", "unknown part 'tail'"), ("/error", "HTTP 500"),
    ("/slow", "not reachable"), ("/missing", "HTTP 404"),
])
def test_failures_fall_back_to_rules_with_a_warning(server, route, reason):
    started = time.monotonic()
    with pytest.warns(RuntimeWarning, match=reason):
        d = decompose_llm(TEXT, server + route, timeout=0.5)
    assert d == decompose(TEXT)
    assert d["source"] == "rules"
    if route == "/slow":
        assert time.monotonic() - started < 1.9  # gave up before the reply came


def test_unreachable_and_non_http_urls_fall_back(server):
    port = int(server.rsplit(":", 1)[1])
    closed = f"http://127.0.0.1:{port + 1 if port < 65535 else port - 1}"
    for url in (closed, "file:///etc/passwd", "ftp://127.0.0.1/x", "not a url"):
        with pytest.warns(RuntimeWarning, match="using the rules"):
            assert decompose_llm(TEXT, url, timeout=0.5)["source"] == "rules"


def test_chat_url_forms():
    assert chat_url("http://h:1") == "http://h:1/v1/chat/completions"
    assert chat_url("http://h:1/v1/") == "http://h:1/v1/chat/completions"
    assert chat_url("https://h/v1/chat/completions") == "https://h/v1/chat/completions"
    with pytest.raises(MotionError, match="not an http"):
        chat_url("file:///x")


def test_prompt_follows_the_papers_and_shows_the_vocabulary():
    system, user = build_messages("a man jumps", style="happy")
    assert system["role"] == "system" and user["content"] == "Text: a man jumps\nStyle: happy\nJSON:"
    for word in ("then", "twice", "JSON", "left_arm", V.IDLE["left_arm"], "waves the right hand",
                 "kicks with the left leg"):
        assert word in system["content"], word


def test_parse_reply_rejects_missing_content():
    with pytest.raises(MotionError, match="choices"):
        parse_reply({"error": "x"}, TEXT)
    with pytest.raises(MotionError, match="'periods' is not a non-empty list"):
        parse_reply(_chat(json.dumps({"periods": "x"})), TEXT)
    with pytest.raises(MotionError, match="content is not text"):
        parse_reply({"choices": [{"message": {"content": None}}]}, TEXT)


def test_cli_llm_fallback_warns_on_stderr(server):
    import subprocess
    import sys
    r = subprocess.run([sys.executable, "-m", "core", "decompose", TEXT, "--json", "--llm",
                        server + "/error", "--llm-timeout", "2"],
                       cwd=REPO_ROOT, capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 0
    assert json.loads(r.stdout)["source"] == "rules"
    assert "HTTP 500" in r.stderr and "using the rules" in r.stderr


@pytest.mark.parametrize("args,word", [(["--llm", "ftp://x"], "not an http"),
                                       (["--llm", ""], "not an http"),
                                       (["--llm", "http://127.0.0.1:9", "--llm-timeout", "-1"],
                                        "--llm-timeout")])
def test_cli_bad_llm_options_are_errors(args, word):
    import subprocess
    import sys
    r = subprocess.run([sys.executable, "-m", "core", "decompose", "walks", *args], cwd=REPO_ROOT,
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and r.stdout == ""
    assert r.stderr.startswith("error:") and word in r.stderr and len(r.stderr.splitlines()) == 1
