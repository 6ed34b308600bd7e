"""A chat-completions server on 127.0.0.1 for the describer tests (a test helper, not a test module).

:func:`serve` answers ``POST /v1/chat/completions`` with ``answer(body) -> (status, bytes)``
in a thread and yields the base URL; the requests it saw are kept in ``server.seen``.
:func:`model_answer` is the answer of a real model: the last user message is given to a
:class:`~ltlaux.generation.describe.Describer` and its text returned as OpenAI's API does.
"""

from __future__ import annotations

import contextlib
import json
import socket
import threading
from collections.abc import Callable, Iterator
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any

Answer = Callable[[dict[str, Any]], tuple[int, bytes]]


class _Server(ThreadingHTTPServer):
    daemon_threads = True
    seen: list[dict[str, Any]]
    answer: Answer

    def handle_error(self, request: Any, client_address: Any) -> None:
        pass                  # a client that gave up (a timeout test) is no error of the server


class _Handler(BaseHTTPRequestHandler):
    server: _Server

    def do_POST(self) -> None:  # noqa: N802 (http.server's name)
        length = int(self.headers.get("Content-Length", "0"))
        body = json.loads(self.rfile.read(length).decode("utf-8"))
        self.server.seen.append({"path": self.path, "body": body})
        if self.path != "/v1/chat/completions":
            status, data = 404, b'{"error": "not found"}'
        else:
            status, data = self.server.answer(body)
        self.send_response(status)
        self.send_header("Content-Type", "application/json")
        self.send_header("Content-Length", str(len(data)))
        self.end_headers()
        self.wfile.write(data)

    def log_message(self, *args: Any) -> None:
        pass


@contextlib.contextmanager
def serve(answer: Answer) -> Iterator[_Server]:
    """Run the server in a thread; ``server.url`` is its base URL (``http://127.0.0.1:PORT/v1``)."""
    server = _Server(("127.0.0.1", 0), _Handler)
    server.seen, server.answer = [], answer
    server.url = f"http://127.0.0.1:{server.server_address[1]}/v1"  # type: ignore[attr-defined]
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield server
    finally:
        server.shutdown()
        server.server_close()
        thread.join()


def model_answer(describer: Any) -> Answer:
    """Answer every request with ``describer``'s completion of the last user message."""
    def answer(body: dict[str, Any]) -> tuple[int, bytes]:
        prompt = [m["content"] for m in body["messages"] if m["role"] == "user"][-1]
        (text,) = describer.complete([prompt])
        reply = {"id": "chatcmpl-test", "object": "chat.completion", "model": body["model"],
                 "choices": [{"index": 0, "message": {"role": "assistant", "content": text},
                              "finish_reason": "stop"}]}
        return 200, json.dumps(reply).encode("utf-8")
    return answer


def free_port() -> int:
    """A port on 127.0.0.1 that nothing listens on (bound, then released)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])
