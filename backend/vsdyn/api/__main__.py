"""``python -m vsdyn.api``: serve the API with uvicorn (127.0.0.1:8000 unless VSDYN_HOST/PORT)."""

from __future__ import annotations

import uvicorn

from vsdyn.api.app import create_app
from vsdyn.api.settings import Settings


def main() -> None:
    settings = Settings()
    uvicorn.run(
        create_app(settings),
        host=settings.host,
        port=settings.port,
        ws_max_size=max(settings.max_request_bytes + 1024, 1 << 20),
    )


if __name__ == "__main__":
    main()
