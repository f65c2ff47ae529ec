"""modalrub: blade-tip / casing modal interaction, case by case (``modalrub.cli``)."""
