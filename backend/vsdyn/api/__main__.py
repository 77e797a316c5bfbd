"""``python -m vsdyn.api``: serve the API with uvicorn (127.0.0.1:8000 unless VSDYN_HOST/PORT).

A non-loopback VSDYN_HOST is refused unless VSDYN_API_TOKEN is set."""

from __future__ import annotations

import uvicorn

from vsdyn.api.app import create_app
from vsdyn.api.server import check_bind, uvicorn_options
from vsdyn.api.settings import Settings


def main() -> None:
    settings = Settings()
    check_bind(settings)
    uvicorn.run(create_app(settings), **uvicorn_options(settings))


if __name__ == "__main__":
    main()
