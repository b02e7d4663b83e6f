"""Starting the page's web server (viser) on loopback, and stopping it."""

from __future__ import annotations

import ipaddress
import logging
import socket
import warnings

LOOPBACK = "127.0.0.1"


def is_loopback(host: str) -> bool:
    """True for 127.0.0.0/8, ::1 and names that resolve only to them (``localhost``)."""
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        pass
    try:
        infos = socket.getaddrinfo(host, None)
    except socket.gaierror:
        return False
    return bool(infos) and all(ipaddress.ip_address(i[4][0]).is_loopback for i in infos)


def start_server(host: str = LOOPBACK, port: int = 0, *, allow_remote: bool = False,
                 title: str = "armcontrol"):  # fmt: skip
    """A running ``viser.ViserServer`` bound to ``host``:``port`` (0: a free port).

    A host other than loopback is refused unless ``allow_remote`` (the page then shows the arm
    to anyone who can reach the port; commands still need the token).
    """
    if not allow_remote and not is_loopback(host):
        raise ValueError(
            f"the page binds to loopback only (got host {host!r}); allow it explicitly "
            "(--allow-remote, allow_remote=True) to serve it on another interface"
        )
    import viser

    logging.getLogger("websockets").setLevel(logging.CRITICAL)
    # a panel updated while its browser disconnects: viser warns, the update is dropped
    warnings.filterwarnings("ignore", message="Queued a .* on a closed connection")
    server = viser.ViserServer(host=host, port=port, label=title, verbose=False)
    server.gui.configure_theme(control_width="large", show_share_button=False,
                               show_logo=False)  # fmt: skip
    server.scene.set_up_direction("+z")
    return server


def url_of(server) -> str:
    host = server.get_host()
    host = LOOPBACK if host in ("0.0.0.0", "") else host
    return f"http://{host}:{server.get_port()}/"
