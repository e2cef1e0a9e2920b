"""The bblib HTTP/JSON API (version 1) as typed Python calls.

Errors are raised as ApiError (the server answered with an error body: status, code, message,
details) or ConnectionFailed (no answer after the retries). Writes of experiences are safe to
retry: the server recognises a repeated experience_id with the same content as a duplicate, so
the client retries them on connection failures and 503 answers with the same body.
"""

import json
import time
import urllib.error
import urllib.parse
import urllib.request


class ApiError(Exception):
    """The server refused a request: HTTP status and the error body's code, message, details."""

    def __init__(self, status, code, message, details=None):
        super().__init__(f"{status} {code}: {message}")
        self.status = status
        self.code = code
        self.message = message
        self.details = details or {}


class ConnectionFailed(Exception):
    """The server could not be reached (after the retries)."""


class Client:
    """A client of one bblib server. Thread-compatible (one client per thread)."""

    def __init__(self, base_url, token=None, read_token=None, timeout=10.0, retries=5,
                 backoff=0.2):
        self.base_url = base_url.rstrip("/")
        self.token = token
        self.read_token = read_token
        self.timeout = timeout
        self.retries = retries
        self.backoff = backoff

    # -- transport ---------------------------------------------------------------------------

    def _request(self, method, path, body=None, params=None, retry=False, raw=False):
        url = self.base_url + path
        if params:
            url += "?" + urllib.parse.urlencode({k: v for k, v in params.items() if v is not None})
        data = None
        headers = {"Accept": "application/json"}
        if body is not None:
            data = body.encode("utf-8") if isinstance(body, str) else json.dumps(body).encode()
            headers["Content-Type"] = "application/json"
        writes = method in ("POST", "DELETE") and not path.endswith("/query")
        token = self.token if writes else (self.read_token or self.token)
        if token:
            headers["Authorization"] = "Bearer " + token
        attempts = self.retries + 1 if retry else 1
        last_error = None
        for attempt in range(attempts):
            request = urllib.request.Request(url, data=data, method=method, headers=headers)
            try:
                with urllib.request.urlopen(request, timeout=self.timeout) as response:
                    payload = response.read()
                    if raw:
                        return payload.decode("utf-8")
                    return json.loads(payload) if payload else None
            except urllib.error.HTTPError as error:
                payload = error.read()
                try:
                    err = json.loads(payload)["error"]
                except (ValueError, KeyError, TypeError):
                    err = {"code": "http_error", "message": payload.decode("utf-8", "replace")}
                api_error = ApiError(error.code, err.get("code"), err.get("message"),
                                     err.get("details"))
                if error.code == 503 and attempt + 1 < attempts:
                    last_error = api_error
                    time.sleep(self.backoff * (2 ** attempt))
                    continue
                raise api_error from None
            except (urllib.error.URLError, ConnectionError, TimeoutError) as error:
                last_error = error
                if attempt + 1 < attempts:
                    time.sleep(self.backoff * (2 ** attempt))
                    continue
        raise ConnectionFailed(f"{method} {url}: {last_error}")

    # -- the API -----------------------------------------------------------------------------

    def health(self):
        return self._request("GET", "/v1/health")

    def casebases(self):
        return self._request("GET", "/v1/casebases")["casebases"]

    def casebase(self, name):
        return self._request("GET", f"/v1/casebases/{_q(name)}")

    def create_casebase(self, schema):
        return self._request("POST", "/v1/casebases", schema)

    def put_behavior(self, casebase, behavior):
        return self._request("POST", f"/v1/casebases/{_q(casebase)}/behaviors", behavior)

    def behavior(self, casebase, name):
        return self._request("GET", f"/v1/casebases/{_q(casebase)}/behaviors/{_q(name)}")

    def behaviors(self, casebase):
        return self._request("GET", f"/v1/casebases/{_q(casebase)}/behaviors")["behaviors"]

    def put_configuration(self, casebase, configuration):
        return self._request("POST", f"/v1/casebases/{_q(casebase)}/configurations",
                             configuration)

    def configuration(self, casebase, name):
        return self._request("GET", f"/v1/casebases/{_q(casebase)}/configurations/{_q(name)}")

    def configurations(self, casebase):
        return self._request("GET",
                             f"/v1/casebases/{_q(casebase)}/configurations")["configurations"]

    def record_experience(self, casebase, experience):
        """Records one experience; retried with the same experience_id until acknowledged."""
        return self._request("POST", f"/v1/casebases/{_q(casebase)}/experiences", experience,
                             retry=True)

    def record_experiences(self, casebase, experiences):
        """Records a batch (all or nothing); retried like record_experience."""
        return self._request("POST", f"/v1/casebases/{_q(casebase)}/experiences",
                             {"experiences": list(experiences)}, retry=True)

    def query(self, casebase, query):
        return self._request("POST", f"/v1/casebases/{_q(casebase)}/query", query)

    def evaluations(self, casebase, setup=None, configuration=None, offset=0, limit=1000):
        return self._request("GET", f"/v1/casebases/{_q(casebase)}/evaluations",
                             params={"setup": setup, "configuration": configuration,
                                     "offset": offset, "limit": limit})

    def stats(self, casebase, setup=None):
        return self._request("GET", f"/v1/casebases/{_q(casebase)}/stats",
                             params={"setup": setup})

    def forget(self, casebase, source):
        return self._request("DELETE", f"/v1/casebases/{_q(casebase)}/experiences",
                             params={"source": source})

    def export(self, casebase, fmt="json"):
        return self._request("GET", f"/v1/casebases/{_q(casebase)}/export",
                             params={"format": fmt}, raw=True)

    def import_document(self, casebase, document):
        return self._request("POST", f"/v1/casebases/{_q(casebase)}/import", document)


def _q(segment):
    return urllib.parse.quote(segment, safe="~")
