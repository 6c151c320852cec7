from vastpath.cli import main

main()
