from gunbu.cli import run

run()
