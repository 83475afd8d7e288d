"""An existing Dask cluster a study's runs go to: the scheduler's address
and, for ``tls://`` (or ``wss://``), the certificates Dask's ``Security``
needs, given as files or taken from Dask's configuration
(``distributed.comm.tls.ca-file``, ``.client.cert``, ``.client.key``).

A plain ``tcp://`` scheduler is neither authenticated nor encrypted:
whoever can reach its port can run code on its workers. On a loopback
address that is this machine's business; on any other,
:func:`unauthenticated_warning` says so in one line."""

from __future__ import annotations

import dataclasses
import ipaddress
import os
from pathlib import Path

from sprayer_drake.core.errors import InputError, brief

SCHEMES = ("tcp://", "tls://", "ws://", "wss://", "inproc://")
ENCRYPTED_SCHEMES = ("tls://", "wss://")
PLAIN_SCHEMES = ("tcp://", "ws://")
LOOPBACK_NAMES = ("localhost", "localhost.localdomain", "ip6-localhost")
TLS_OPTIONS = {
    "ca_file": "--tls-ca-file",
    "cert": "--tls-cert",
    "key": "--tls-key",
}
"""Field -> command-line flag."""
TLS_CONFIG = (
    "distributed.comm.tls.ca-file",
    "distributed.comm.tls.client.cert",
)
"""The Dask configuration keys that stand in for the flags (the key may
sit in the certificate file, so ``client.key`` is optional there)."""


@dataclasses.dataclass(frozen=True)
class SchedulerAddress:
    """``address`` (``tls://HOST:PORT``...) and, for an encrypted one, the
    PEM files: the certificate authority that signed the cluster's
    certificates, this client's certificate and its private key. Without
    them an encrypted address uses Dask's configuration."""

    address: str
    ca_file: Path | None = None
    cert: Path | None = None
    key: Path | None = None

    @property
    def encrypted(self) -> bool:
        return self.address.startswith(ENCRYPTED_SCHEMES)

    def security(self):
        """The ``distributed.Security`` to connect with (None for a plain
        address: Dask's default)."""
        if not self.encrypted:
            return None
        from distributed import Security

        if self.ca_file is None:
            return Security(require_encryption=True)  # Dask's configuration
        return Security(
            tls_ca_file=str(self.ca_file),
            tls_client_cert=str(self.cert),
            tls_client_key=str(self.key),
            require_encryption=True,
        )


def scheduler_address(
    address: str,
    ca_file: str | Path | None = None,
    cert: str | Path | None = None,
    key: str | Path | None = None,
    source: str = "command line",
) -> SchedulerAddress:
    """The checked :class:`SchedulerAddress`; InputError (naming the flag)
    for an address Dask cannot take, certificates for a plain address,
    a partial set of files, a file that cannot be read, or an encrypted
    address with neither files nor Dask's configuration."""
    if not isinstance(address, str) or not address.startswith(SCHEMES):
        raise InputError(
            f"expected an address like tcp://HOST:PORT or tls://HOST:PORT, "
            f"got {brief(address)}",
            source=source,
            field="--scheduler",
        )
    files = {"ca_file": ca_file, "cert": cert, "key": key}
    given = {name: Path(p) for name, p in files.items() if p is not None}
    if given and not address.startswith(ENCRYPTED_SCHEMES):
        first = TLS_OPTIONS[next(iter(given))]
        raise InputError(
            f"certificates are for a tls:// or wss:// scheduler, got "
            f"{brief(address)}",
            source=source,
            field=first,
        )
    if given:
        for name, flag in TLS_OPTIONS.items():
            if name not in given:
                others = " and ".join(
                    TLS_OPTIONS[n] for n in TLS_OPTIONS if n in given
                )
                raise InputError(
                    f"missing: a TLS connection needs all three of "
                    f"--tls-ca-file, --tls-cert, --tls-key (given {others})",
                    source=source,
                    field=flag,
                )
            path = given[name]
            if not path.is_file() or not os.access(path, os.R_OK):
                raise InputError(
                    f"cannot read {path}", source=source, field=flag
                )
    elif address.startswith(ENCRYPTED_SCHEMES):
        import dask

        if any(dask.config.get(k, None) is None for k in TLS_CONFIG):
            raise InputError(
                f"{brief(address)} needs certificates: give --tls-ca-file, "
                "--tls-cert and --tls-key, or set "
                + " and ".join(TLS_CONFIG)
                + " in Dask's configuration",
                source=source,
                field="--scheduler",
            )
    return SchedulerAddress(address, **given)


def host(address: str) -> str:
    """The host part of ``scheme://HOST:PORT`` (brackets of an IPv6
    literal removed)."""
    rest = address.split("://", 1)[-1].split("/", 1)[0]
    if rest.startswith("["):
        return rest[1:].split("]", 1)[0]
    return rest.rsplit(":", 1)[0] if rest.count(":") == 1 else rest


def is_loopback(name: str) -> bool:
    if name.lower() in LOOPBACK_NAMES:
        return True
    try:
        return ipaddress.ip_address(name).is_loopback
    except ValueError:
        return False


def unauthenticated_warning(address: str) -> str | None:
    """One line for a plain (tcp://, ws://) scheduler off this machine,
    else None."""
    if not address.startswith(PLAIN_SCHEMES) or is_loopback(host(address)):
        return None
    return (
        f"sprayer-drake: warning: --scheduler {address} is not a loopback "
        "address and a plain connection is neither authenticated nor "
        "encrypted: anyone who reaches it can run code on its workers "
        "(use tls:// with --tls-ca-file, --tls-cert, --tls-key)"
    )
