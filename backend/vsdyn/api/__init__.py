"""The HTTP service of VSDyn (FastAPI). The core package never imports this one."""

from vsdyn.api.app import create_app
from vsdyn.api.settings import Settings

__all__ = ["Settings", "create_app"]
