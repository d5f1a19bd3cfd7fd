"""Pictures and tables: SVG/PNG of floorplans and runs, animated HTML, the terminal trace table."""
