"""bblib: a Python client for the bblib behavior-library server (standard library only).

    from bblib import Client
    client = Client("http://127.0.0.1:8080", token="...")
    client.record_experience("hexapod", {...})   # retried with the same experience_id
    answer = client.query("hexapod", {"state": {...}, "task": {...}})
"""

from .client import ApiError, Client, ConnectionFailed

__all__ = ["ApiError", "Client", "ConnectionFailed"]
