"""Print the OpenAPI schema of the VSDyn service (used by `npm run gen:api`)."""

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "backend"))


def main() -> None:
    from vsdyn.api import app as app_module

    app = getattr(app_module, "app", None)
    if app is None:
        app = app_module.create_app()
    json.dump(app.openapi(), sys.stdout, ensure_ascii=False)


if __name__ == "__main__":
    main()
