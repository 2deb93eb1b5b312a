from shadelab.cli import main

raise SystemExit(main())
