"""An existing Dask cluster over TLS (issue 33, item 5): ``--scheduler
tls://`` with certificates given by flags reaches a local TLS scheduler
with self-signed certificates and gives the local pool's metrics; wrong
or missing certificates, and certificates for a plain address, are one
line and exit 2; a plain address off this machine is warned about in one
line."""

import argparse
import logging

import pytest
from cli_helpers import run_cli, write

from sprayer_drake.core.errors import InputError
from sprayer_drake.study.cluster import (
    host,
    scheduler_address,
    unauthenticated_warning,
)
from sprayer_drake.study.runner import run_study
from sprayer_drake.study.spec import load_study

GRID = """\
name: g
defaults: {terrain: flat, duration_s: 0.4}
sweep:
  id: damp
  design: grid
  parameters:
    air_spring.damping_rebound_N_s_m: [12000, 20000]
"""


def pem_files(folder, security):
    """Security.temporary()'s in-memory PEMs as the three files the flags
    take (one self-signed certificate serves every role)."""
    ca = write(folder, security.tls_ca_file, "ca.pem")
    cert = write(folder, security.tls_client_cert, "cert.pem")
    key = write(folder, security.tls_client_key, "key.pem")
    return ca, cert, key


def test_the_address_and_certificate_checks(tmp_path, monkeypatch):
    import dask

    ca, cert, key = (write(tmp_path, "x", n) for n in ("a", "b", "c"))
    ok = scheduler_address("tls://127.0.0.1:8786", ca, cert, key)
    assert ok.encrypted and ok.cert == cert
    assert ok.security().require_encryption
    assert scheduler_address("tcp://127.0.0.1:8786").security() is None
    cases = [
        (
            ("tcp://10.0.0.2:8786", ca, cert, key),
            "--tls-ca-file: certificates are for a tls:// or wss:// scheduler",
        ),
        (
            ("tls://10.0.0.2:8786", ca, cert, None),
            "--tls-key: missing: a TLS connection needs all three",
        ),
        (
            ("tls://10.0.0.2:8786", ca, tmp_path / "no.pem", key),
            f"--tls-cert: cannot read {tmp_path / 'no.pem'}",
        ),
        (("10.0.0.2:8786",), "--scheduler: expected an address like"),
    ]
    with dask.config.set({"distributed.comm.tls.ca-file": None}):
        cases.append(
            (
                ("tls://10.0.0.2:8786",),
                "--scheduler: 'tls://10.0.0.2:8786' "
                "needs certificates: give --tls-ca-file",
            )
        )
        for args, words in cases:
            with pytest.raises(InputError) as info:
                scheduler_address(*args)
            message = str(info.value)
            assert message.startswith("command line: " + words), message
            assert "\n" not in message
    # Dask's configuration stands in for the flags
    with dask.config.set(
        {
            "distributed.comm.tls.ca-file": str(ca),
            "distributed.comm.tls.client.cert": str(cert),
        }
    ):
        assert scheduler_address("tls://10.0.0.2:8786").ca_file is None


@pytest.mark.parametrize(
    "address, warned",
    [
        ("tcp://127.0.0.1:8786", False),
        ("tcp://localhost:8786", False),
        ("tcp://[::1]:8786", False),
        ("inproc://10.1.2.3/1/2", False),
        ("tcp://10.1.2.3:8786", True),
        ("tcp://scheduler.farm.example:8786", True),
        ("ws://[2001:db8::1]:8786", True),
    ],
)
def test_a_plain_address_off_this_machine_is_warned_about(
    address, warned, capsys
):
    from sprayer_drake.cli.study import cluster_option

    args = argparse.Namespace(
        scheduler=address,
        executor=None,
        tls_ca_file=None,
        tls_cert=None,
        tls_key=None,
    )
    cluster_option(args)
    err = capsys.readouterr().err
    assert args.executor == "dask"
    assert bool(err) == warned
    assert err.count("\n") == (1 if warned else 0)
    if warned:
        assert "not a loopback address" in err and address in err
        assert unauthenticated_warning(address) in err


def test_host_parts():
    assert host("tcp://10.1.2.3:8786") == "10.1.2.3"
    assert host("tcp://[::1]:8786") == "::1"
    assert host("tcp://name.example") == "name.example"


def test_certificate_flags_without_a_scheduler_exit_2(tmp_path):
    study = write(tmp_path, GRID)
    out = tmp_path / "out"
    result = run_cli(
        "study", str(study), "--out", str(out), "--tls-cert", "c.pem"
    )
    assert result.returncode == 2
    assert result.stderr.strip() == (
        "sprayer-drake: error: command line: --tls-cert: only with "
        "--scheduler tls://HOST:PORT"
    )
    assert not out.exists()


@pytest.mark.slow
def test_a_tls_cluster_with_self_signed_certificates(tmp_path):
    """A local TLS scheduler and worker (self-signed certificates): the
    CLI given the three files runs the study on it with the local pool's
    metrics; given a certificate authority that did not sign the
    cluster's, it exits 2 in one line and writes nothing."""
    from distributed import LocalCluster, Security

    study_file = write(tmp_path, GRID)
    study = load_study(study_file)
    local = tmp_path / "local"
    assert run_study(study, local, workers=1, progress=False).exit_code == 0
    security = Security.temporary()
    ca, cert, key = pem_files(tmp_path, security)
    with LocalCluster(
        n_workers=1,
        threads_per_worker=1,
        processes=True,
        protocol="tls://",
        security=security,
        dashboard_address=":0",
        memory_limit=0,
        silence_logs=logging.CRITICAL,
    ) as cluster:
        address = cluster.scheduler_address
        assert address.startswith("tls://127.0.0.1:")
        out = tmp_path / "tls"
        result = run_cli(
            "study",
            str(study_file),
            "--out",
            str(out),
            "--no-progress",
            "--scheduler",
            address,
            "--tls-ca-file",
            str(ca),
            "--tls-cert",
            str(cert),
            "--tls-key",
            str(key),
        )
        assert result.returncode == 0, result.stderr
        assert "warning" not in result.stderr
        for run_id in study.run_ids:
            assert (out / "runs" / run_id / "metrics.json").read_bytes() == (
                local / "runs" / run_id / "metrics.json"
            ).read_bytes()
        assert (out / "metrics.csv").read_bytes() == (
            local / "metrics.csv"
        ).read_bytes()
        # certificates this cluster does not trust
        (tmp_path / "other").mkdir()
        stranger = pem_files(tmp_path / "other", Security.temporary())
        refused = tmp_path / "refused"
        result = run_cli(
            "study",
            str(study_file),
            "--out",
            str(refused),
            "--scheduler",
            address,
            "--tls-ca-file",
            str(stranger[0]),
            "--tls-cert",
            str(stranger[1]),
            "--tls-key",
            str(stranger[2]),
        )
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.stderr
    assert lines[0].startswith(
        "sprayer-drake: error: command line: --scheduler: cannot reach the "
        f"Dask scheduler '{address}'"
    ), lines
    assert not refused.exists()
