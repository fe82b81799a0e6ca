"""Optuna storages for sweeps: a journal file or a database, named so no password shows.

``storage`` is a path ending in ``.log`` (an Optuna journal file; the default is
``OUT/optuna.log``) or an Optuna RDB URL: ``postgresql+psycopg://USER:PASSWORD@HOST/DB``
(psycopg 3, ``pip install 'psycopg[binary]'``), ``mysql+pymysql://...`` or
``sqlite:///PATH``. A bare ``postgresql://`` takes the SQLAlchemy version's default
driver (psycopg2 before SQLAlchemy 2.1), so the package names the driver.

Wherever a URL is written or shown (``sweep.json``, errors) it is :func:`masked_url`:
its password, in the user part or the query string, is ``***``.
"""

from __future__ import annotations

import importlib.util
import re
import time
from pathlib import Path
from typing import Any

from optuna.storages import RDBStorage
from optuna.storages.journal import JournalFileBackend, JournalStorage

from vine_mujoco.config.outputs import check_output_dir

try:  # SQLAlchemy comes with Optuna's RDB storage; the fallback parses URLs by hand
    from sqlalchemy.engine import make_url
except ImportError:  # pragma: no cover - Optuna's dependencies include SQLAlchemy
    make_url = None

RDB_ATTEMPTS = 5
"""Tries at opening an RDB storage (workers starting together race to create its tables)."""
URL_FORMS = "postgresql+psycopg://, mysql+pymysql://, sqlite:///"
"""The RDB URL forms the package's messages recommend."""
DRIVER_PACKAGES = {
    "psycopg": "'psycopg[binary]'",
    "psycopg2": "psycopg2-binary",
    "pg8000": "pg8000",
    "pymysql": "pymysql",
    "mysqldb": "mysqlclient",
    "mysqlconnector": "mysql-connector-python",
}
"""The pip package of each SQLAlchemy driver name."""
RECOMMENDED = {
    "postgresql": ("postgresql+psycopg://", "psycopg", "'psycopg[binary]'"),
    "mysql": ("mysql+pymysql://", "pymysql", "pymysql"),
}
"""Per database: the URL form recommended, its driver's module and its pip package."""
_SECRET_QUERY = re.compile(r"([?&](?:password|passwd|pwd)=)[^&#]*", re.IGNORECASE)


def masked_url(text: str) -> str:
    """``text`` with the password of a URL in it replaced by ``***`` (a path is unchanged).

    ``postgresql+psycopg://user:secret@host/db`` becomes
    ``postgresql+psycopg://user:***@host/db``; a ``password=`` query value is masked too.
    """
    if "://" not in text:
        return text
    masked = None
    if make_url is not None:
        try:
            masked = make_url(text).render_as_string(hide_password=True)
        except Exception:  # noqa: BLE001 - not a URL SQLAlchemy parses: mask it by hand
            masked = None
    if masked is None:
        scheme, rest = text.split("://", 1)
        end = min((rest.find(c) for c in "/?#" if c in rest), default=len(rest))
        netloc, tail = rest[:end], rest[end:]
        if "@" in netloc:
            user, host = netloc.rsplit("@", 1)
            if ":" in user:
                user = user.split(":", 1)[0] + ":***"
            netloc = f"{user}@{host}"
        masked = f"{scheme}://{netloc}{tail}"
    return _SECRET_QUERY.sub(r"\g<1>***", masked)


def _secrets(text: str) -> list[str]:
    """The password of URL ``text`` as written and as decoded (for scrubbing messages).

    Passwords under 4 characters are left out: replacing them would garble the message.
    """
    found = [m.group(0).split("=", 1)[1] for m in _SECRET_QUERY.finditer(text)]
    rest = text.split("://", 1)[-1].split("/", 1)[0]
    if "@" in rest and ":" in rest.rsplit("@", 1)[0]:
        found.append(rest.rsplit("@", 1)[0].split(":", 1)[1])
    if make_url is not None:
        try:
            password = make_url(text).password
        except Exception:  # noqa: BLE001 - unparsable: the raw forms above
            password = None
        if password:
            found.append(str(password))
    return sorted({s for s in found if len(s) >= 4 and s != "***"}, key=len, reverse=True)


def _scrub(message: str, url: str) -> str:
    """``message`` with the password of ``url`` (any form) replaced by ``***``."""
    for secret in _secrets(url):
        message = message.replace(secret, "***")
    return message


def _driver_hint(url: str, exc: BaseException) -> str:
    """What to install (or which URL to give) when the driver of ``url`` does not import."""
    missing = next(
        (
            e.name
            for e in (exc, exc.__cause__, exc.__context__)
            if isinstance(e, ModuleNotFoundError) and e.name
        ),
        None,
    )
    scheme = url.split("://", 1)[0]
    backend, _, driver = scheme.partition("+")
    if make_url is not None:
        try:
            parsed = make_url(url)
            backend, driver = parsed.get_backend_name(), parsed.get_driver_name()
        except Exception:  # noqa: BLE001 - the scheme's own parts
            pass
    what = f"{missing or driver or 'its driver'} is not installed"
    if "+" not in scheme and driver:  # the SQLAlchemy version's default driver
        what = f"{scheme}:// means {backend}+{driver}:// here, and {what}"
    form = RECOMMENDED.get(backend)
    if form is None:
        package = DRIVER_PACKAGES.get(driver or "")
        todo = f"pip install {package}" if package else f"install the {backend} driver"
        return f"({what}); {todo}"
    recommended, module, package = form
    if driver == module:
        same = "" if "+" in scheme else f" and give a {recommended} URL (any SQLAlchemy)"
        return f"({what}); pip install {package}{same}"
    have = importlib.util.find_spec(module) is not None
    todo = f"give a {recommended} URL" + (f" ({module} is installed)" if have else "")
    if not have:
        todo += f" and pip install {package}"
    if driver in DRIVER_PACKAGES:
        todo += f", or pip install {DRIVER_PACKAGES[driver]} for this one"
    return f"({what}); {todo}"


def _unreachable(exc: Exception) -> bool:
    """Whether opening a database failed for a reason that trying again does not mend."""
    text = str(exc).lower()
    reasons = ("connection refused", "unable to open", "could not translate", "password")
    return any(r in text for r in reasons)


def open_storage(storage: str | Path | None, out: Path) -> tuple[Any, str]:
    """The Optuna storage for ``storage`` (None: ``out/optuna.log``) and its description.

    The description is the journal's path or the URL with its password masked
    (:func:`masked_url`): what ``sweep.json`` records.

    Raises:
        ValueError: ``storage: ...`` for a value that is neither a ``.log`` path nor an
            RDB URL, a journal that cannot be opened, a driver that is not installed
            (naming the URL form and the package), or a database that cannot be
            reached; the URL in the message masked.
    """
    text = str(out / "optuna.log") if storage is None else str(storage)
    if "://" not in text:
        if not text.endswith(".log"):
            raise ValueError(
                f"storage must be an Optuna RDB URL ({URL_FORMS}) or a path ending in .log, "
                f"got {text!r}"
            )
        path = Path(text)
        if storage is not None and not path.parent.is_dir():
            if path.parent.exists():
                raise ValueError(f"storage: {str(path.parent)!r} is not a folder")
            raise ValueError(
                f"storage: folder {str(path.parent)!r} does not exist (a mistyped or unmounted "
                "shared path?); create it first"
            )
        check_output_dir(path.parent, "storage")
        path.parent.mkdir(parents=True, exist_ok=True)
        try:
            return JournalStorage(JournalFileBackend(str(path))), str(path)
        except Exception as exc:  # noqa: BLE001 - a corrupt or unreadable journal
            raise ValueError(f"storage: cannot open the journal {text!r} ({exc})") from None
    shown = masked_url(text)
    for attempt in range(RDB_ATTEMPTS):
        try:
            return RDBStorage(text), shown
        except ImportError as exc:
            hint = _scrub(_driver_hint(text, exc), text)
            raise ValueError(f"storage: no database driver for {shown!r} {hint}") from None
        except Exception as exc:  # noqa: BLE001 - drivers raise many types
            # Workers that start together on a new database race to create its tables:
            # the loser meets a duplicate, and the tables are there when it tries again.
            if attempt == RDB_ATTEMPTS - 1 or _unreachable(exc):
                detail = " ".join(str(exc).split("(Background on")[0].split())[:300]
                detail = _scrub(detail, text)
                raise ValueError(
                    f"storage: cannot open {shown!r} ({type(exc).__name__}: {detail})"
                ) from None
            time.sleep(0.5 + attempt)
    raise AssertionError("unreachable")  # pragma: no cover
