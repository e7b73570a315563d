from auxbear.cli import main

main()
