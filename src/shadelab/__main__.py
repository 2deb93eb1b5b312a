from shadelab.cli.main import main

raise SystemExit(main())
