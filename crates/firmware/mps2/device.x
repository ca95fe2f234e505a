/* mps2-an386: every interrupt this crate's vector table names defaults to DefaultHandler. */
PROVIDE(UART0RX = DefaultHandler);
PROVIDE(UART0TX = DefaultHandler);
PROVIDE(UART1RX = DefaultHandler);
PROVIDE(UART1TX = DefaultHandler);
PROVIDE(UART2RX = DefaultHandler);
PROVIDE(UART2TX = DefaultHandler);
PROVIDE(TIMER0 = DefaultHandler);
PROVIDE(TIMER1 = DefaultHandler);
PROVIDE(DUALTIMER = DefaultHandler);
PROVIDE(UARTOVF = DefaultHandler);
PROVIDE(ETHERNET = DefaultHandler);
PROVIDE(UART3RX = DefaultHandler);
PROVIDE(UART3TX = DefaultHandler);
PROVIDE(UART4RX = DefaultHandler);
PROVIDE(UART4TX = DefaultHandler);
