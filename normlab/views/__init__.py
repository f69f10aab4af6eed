"""What is drawn and shown: the palette, renderers, matplotlib plots, figures, widgets and static page twins."""
