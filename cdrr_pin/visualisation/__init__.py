"""Views and exports of robots and runs: the browser animation and the MuJoCo file command."""
